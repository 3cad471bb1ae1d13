// latticeskin shader contract: lattice conventions (first piece of every FFD variant).
//
// An engine deforms its own vertices with latticeskin by pasting, after its #version line
// (GLSL 330 core or newer, or Vulkan GLSL 450), the contract's defines and pieces in this
// order, then its own main() calling the ls_* functions:
//   [instances.glsl,] lattice.glsl, one storage piece (ffd_uniform.glsl, ffd_buffer.glsl,
//   ffd_texture.glsl or, instanced, ffd_packed.glsl), ffd_exact.glsl (not with
//   ffd_texture.glsl), ffd.glsl [, skin.glsl or skin_packed.glsl [, blend.glsl]]
//   (skin.glsl or skin_packed.glsl alone for direct skinning)
// latticeskin::gl::contract_sources() returns that list; the files are installed in
// share/latticeskin/shaders/. Every identifier the contract declares starts with ls_ / LS_
// (or Latticeskin for block names).
//
// Conventions (the same as the CPU lattice layer's): the lattice has nx*ny*nz control points,
// point (i,j,k) at index i + nx*(j + ny*k); cell (ci,cj,ck) uses points ci..ci+3, cj..cj+3,
// ck..ck+3 and Eq. 1 weights them with the uniform cubic B-spline basis at (s,t,u) in [0,1]^3.
//
// Vertex inputs (MeshBuffers uploads them; locations are those of its vertex array):
//   uint cell (location 4, GL_UNSIGNED_INT): the cell as three 10-bit coordinates
//        ci | cj << 10 | ck << 20, bit 31 set for a vertex outside the lattice;
//   vec3 stu  (location 5): (s,t,u);
//   vec3 lattice_normal (location 2): J0^T n, the rest normal as a covector of parameter
//        space (J0: the rest lattice's Jacobian at the embedding); the rest normal n itself
//        for a vertex outside the lattice;
//   vec3 position (location 0), vec3 normal (location 1): the rest position and normal.
//
// Uniform: the lattice size, ivec3(nx, ny, nz) (DeformerBuffers::lattice()). By default the
// loose uniform ls_lattice_size; define LS_LATTICE_SIZE before this piece to read it from
// elsewhere (e.g. a Vulkan push constant: #define LS_LATTICE_SIZE pc.lattice_size).

#ifndef LS_LATTICE_SIZE
uniform ivec3 ls_lattice_size;
#define LS_LATTICE_SIZE ls_lattice_size
#endif

ivec3 ls_cell(uint packed_cell) {
    return ivec3(packed_cell & 1023u, (packed_cell >> 10) & 1023u, (packed_cell >> 20) & 1023u);
}

bool ls_outside(uint packed_cell) { return (packed_cell & 0x80000000u) != 0u; }

// B0..B3 at s.
vec4 ls_bspline_weights(float s) {
    float s2 = s * s;
    float s3 = s2 * s;
    float r = 1.0 - s;
    return vec4(r * r * r, 3.0 * s3 - 6.0 * s2 + 4.0, -3.0 * s3 + 3.0 * s2 + 3.0 * s + 1.0, s3) *
           (1.0 / 6.0);
}

// dB0/ds..dB3/ds at s.
vec4 ls_bspline_derivatives(float s) {
    float s2 = s * s;
    float r = 1.0 - s;
    return vec4(-r * r, 3.0 * s2 - 4.0 * s, -3.0 * s2 + 2.0 * s + 1.0, s2) * 0.5;
}

// cof(J) * m for J = [ds dt du] (columns): the deformed normal, up to a positive factor, of a
// surface whose rest normal in lattice parameter space is m. The deformation maps rest
// positions F0(s,t,u) to F(s,t,u), so it carries a rest normal n to J^-T J0^T n, i.e. (up to a
// positive factor) cof(J) m with m = J0^T n.
vec3 ls_cofactor_times(vec3 ds, vec3 dt, vec3 du, vec3 m) {
    return m.x * cross(dt, du) + m.y * cross(du, ds) + m.z * cross(ds, dt);
}
