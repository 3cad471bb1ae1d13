// latticeskin shader contract: the lattice deformation (FFD) of one vertex, on whichever
// storage piece precedes it. Results are in the lattice's space (the character's model space).
// Vertices outside the lattice keep their rest position and normal.

// Deformed position of a vertex embedded at (cell, stu); arguments as in lattice.glsl.
vec3 ls_ffd_position(uint cell, vec3 stu, vec3 rest_position) {
    return ls_outside(cell) ? rest_position : ls_storage_point(ls_ffd_sum(ls_cell(cell), stu));
}

// Deformed position (returned) and unit normal, cof(J) * lattice_normal normalised.
vec3 ls_ffd(uint cell, vec3 stu, vec3 rest_position, vec3 lattice_normal, out vec3 normal) {
    vec3 ds, dt, du;
    vec3 position = ls_storage_point(ls_ffd_sum_jacobian(ls_cell(cell), stu, ds, dt, du));
    vec3 scale = ls_storage_scale();
    bool outside = ls_outside(cell);
    normal = normalize(outside ? lattice_normal
                               : ls_cofactor_times(scale * ds, scale * dt, scale * du,
                                                   lattice_normal));
    return outside ? rest_position : position;
}
