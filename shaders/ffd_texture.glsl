// latticeskin shader contract: control points in a GL_RGBA32F 3-D texture (nx x ny x nz,
// texel (i,j,k) = point (i,j,k), xyz; linear filtering, clamp to edge, one level), evaluated
// the Sigg & Hadwiger way: per axis the four B-spline weights w0..w3 become two linear
// fetches, g0 * lerp(P0, P1, w1 / g0) + g1 * lerp(P2, P3, w3 / g1) with g0 = w0 + w1,
// g1 = w2 + w3, so Eq. 1 takes 8 trilinear fetches instead of 64 reads. The derivative weights
// keep one sign within each pair (dB0, dB1 <= 0 <= dB2, dB3 on [0,1]), so each partial
// derivative is the same construction with the derivative pair on its own axis: 8 more fetches
// per axis. Exact in exact arithmetic; its precision is that of the implementation's texture
// filter (full fp32 on llvmpipe, about 8-bit weights on most GPUs): Renderer::check_paths
// measures it. Used without ffd_exact.glsl.
//
// sampler3D ls_control_point_texture: set it to the unit the deformer is bound at
// (Renderer::bind_deformer). Define LS_CONTROL_POINT_TEXTURE_LAYOUT to give it a layout.

#ifndef LS_CONTROL_POINT_TEXTURE_LAYOUT
#define LS_CONTROL_POINT_TEXTURE_LAYOUT
#endif

LS_CONTROL_POINT_TEXTURE_LAYOUT uniform sampler3D ls_control_point_texture;

vec3 ls_control_point(int index) {
    int nx = LS_LATTICE_SIZE.x;
    int ny = LS_LATTICE_SIZE.y;
    ivec3 ijk = ivec3(index % nx, (index / nx) % ny, index / (nx * ny));
    return texelFetch(ls_control_point_texture, ijk, 0).xyz;
}

// The storage holds the control points themselves (see ls_storage_point in ffd_packed.glsl).
vec3 ls_storage_point(vec3 sum) { return sum; }
vec3 ls_storage_scale() { return vec3(1.0); }

// Pair weights g and normalised fetch coordinates of the two pairs of cell coordinate c.
void ls_texture_pairs(vec4 w, float c, float texel_size, out vec2 g, out vec2 coordinate) {
    g = vec2(w.x + w.y, w.z + w.w);
    coordinate = (vec2(c + 0.5, c + 2.5) + vec2(w.y / g.x, w.w / g.y)) * texel_size;
}

vec3 ls_texture_fetch(float x, float y, float z) {
    return textureLod(ls_control_point_texture, vec3(x, y, z), 0.0).xyz;
}

// One z-plane of a separable kernel: the four fetches at z.
vec3 ls_texture_plane(vec2 gx, vec2 cx, vec2 gy, vec2 cy, float z) {
    return gy.x * (gx.x * ls_texture_fetch(cx.x, cy.x, z) + gx.y * ls_texture_fetch(cx.y, cy.x, z)) +
           gy.y * (gx.x * ls_texture_fetch(cx.x, cy.y, z) + gx.y * ls_texture_fetch(cx.y, cy.y, z));
}

// The 8 fetches of one separable kernel (pair weights g*, coordinates c*).
vec3 ls_texture_filter(vec2 gx, vec2 cx, vec2 gy, vec2 cy, vec2 gz, vec2 cz) {
    return gz.x * ls_texture_plane(gx, cx, gy, cy, cz.x) +
           gz.y * ls_texture_plane(gx, cx, gy, cy, cz.y);
}

vec3 ls_ffd_sum(ivec3 cell, vec3 stu) {
    vec3 c = vec3(cell);
    vec3 texel = 1.0 / vec3(LS_LATTICE_SIZE);
    vec2 gx, gy, gz, cx, cy, cz;
    ls_texture_pairs(ls_bspline_weights(stu.x), c.x, texel.x, gx, cx);
    ls_texture_pairs(ls_bspline_weights(stu.y), c.y, texel.y, gy, cy);
    ls_texture_pairs(ls_bspline_weights(stu.z), c.z, texel.z, gz, cz);
    return ls_texture_filter(gx, cx, gy, cy, gz, cz);
}

vec3 ls_ffd_sum_jacobian(ivec3 cell, vec3 stu, out vec3 ds, out vec3 dt, out vec3 du) {
    vec3 c = vec3(cell);
    vec3 texel = 1.0 / vec3(LS_LATTICE_SIZE);
    vec2 gx, gy, gz, cx, cy, cz;
    ls_texture_pairs(ls_bspline_weights(stu.x), c.x, texel.x, gx, cx);
    ls_texture_pairs(ls_bspline_weights(stu.y), c.y, texel.y, gy, cy);
    ls_texture_pairs(ls_bspline_weights(stu.z), c.z, texel.z, gz, cz);
    vec2 hx, hy, hz, dx, dy, dz;
    ls_texture_pairs(ls_bspline_derivatives(stu.x), c.x, texel.x, hx, dx);
    ls_texture_pairs(ls_bspline_derivatives(stu.y), c.y, texel.y, hy, dy);
    ls_texture_pairs(ls_bspline_derivatives(stu.z), c.z, texel.z, hz, dz);
    ds = ls_texture_filter(hx, dx, gy, cy, gz, cz);
    dt = ls_texture_filter(gx, cx, hy, dy, gz, cz);
    du = ls_texture_filter(gx, cx, gy, cy, hz, dz);
    return ls_texture_filter(gx, cx, gy, cy, gz, cz);
}
