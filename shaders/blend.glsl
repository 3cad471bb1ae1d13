// latticeskin shader contract: vertices between the lattice and direct skinning (after the FFD
// pieces and skin.glsl): both deformations, mixed by blend (0: lattice, 1: direct skinning;
// vertex input float blend, location 8). Written as a*(1-b) + c*b rather than mix(), which may
// compute a + b*(c-a): so the ends are exact, and a vertex shared with a lattice or a directly
// skinned triangle lands exactly where ls_ffd or ls_skin puts it.

vec3 ls_blend_position(uint cell, vec3 stu, vec3 rest_position, uvec4 joints, vec4 weights,
                       float blend) {
    vec3 lattice = ls_ffd_position(cell, stu, rest_position);
    vec3 skinned = ls_skin_position(joints, weights, rest_position);
    return lattice * (1.0 - blend) + skinned * blend;
}

// Position (returned) and unit normal; normal is the rest normal (location 1).
vec3 ls_blend(uint cell, vec3 stu, vec3 rest_position, vec3 lattice_normal, vec3 normal,
              uvec4 joints, vec4 weights, float blend, out vec3 blended_normal) {
    vec3 lattice_n, skinned_n;
    vec3 lattice = ls_ffd(cell, stu, rest_position, lattice_normal, lattice_n);
    vec3 skinned = ls_skin(joints, weights, rest_position, normal, skinned_n);
    blended_normal = normalize(lattice_n * (1.0 - blend) + skinned_n * blend);
    return lattice * (1.0 - blend) + skinned * blend;
}
