// latticeskin shader contract: the control points of many instances of one asset, packed, for
// one instanced draw (InstanceBatch; needs instances.glsl).
//
// samplerBuffer ls_packed_control_points (GL_RGBA16, normalised): instance k's point i is
// texel k * nx*ny*nz + i, its xyz quantised to 16 bits within the instance's frame.
// samplerBuffer ls_instance_frames (GL_RGBA32F): texel 2k is instance k's frame origin (xyz),
// texel 2k + 1 its scale (xyz): a point decodes to origin + scale * texel.xyz. Quantising
// rounds to the nearest step, so a decoded point lies within scale / 131070 of the instance's
// control point per axis, and since Eq. 1 is a convex combination of control points, so does
// every deformed position (plus fp32 rounding).
// Set both samplers to the units the batch is bound at (InstanceBatch / Renderer::bind_batch).
// Define LS_PACKED_CONTROL_POINTS_LAYOUT / LS_INSTANCE_FRAMES_LAYOUT to give them layouts.

#ifndef LS_PACKED_CONTROL_POINTS_LAYOUT
#define LS_PACKED_CONTROL_POINTS_LAYOUT
#endif
#ifndef LS_INSTANCE_FRAMES_LAYOUT
#define LS_INSTANCE_FRAMES_LAYOUT
#endif

LS_PACKED_CONTROL_POINTS_LAYOUT uniform samplerBuffer ls_packed_control_points;
LS_INSTANCE_FRAMES_LAYOUT uniform samplerBuffer ls_instance_frames;

int ls_packed_index(int index) {
    return ls_instance * LS_LATTICE_SIZE.x * LS_LATTICE_SIZE.y * LS_LATTICE_SIZE.z + index;
}

// Eq. 1 runs on the quantised values and decodes once: its weights sum to 1 and its
// derivative weights to 0, so decoding the sum equals summing decoded points, and the
// derivatives scale by the frame's scale.
vec3 ls_storage_scale() { return texelFetch(ls_instance_frames, 2 * ls_instance + 1).xyz; }
vec3 ls_storage_point(vec3 sum) {
    return texelFetch(ls_instance_frames, 2 * ls_instance).xyz + ls_storage_scale() * sum;
}

vec3 ls_control_point(int index) {
    return ls_storage_point(texelFetch(ls_packed_control_points, ls_packed_index(index)).xyz);
}

// Points first .. first + 3 (one x-row of a cell), quantised.
void ls_control_row(int first, out vec3 p0, out vec3 p1, out vec3 p2, out vec3 p3) {
    int base = ls_packed_index(first);
    p0 = texelFetch(ls_packed_control_points, base).xyz;
    p1 = texelFetch(ls_packed_control_points, base + 1).xyz;
    p2 = texelFetch(ls_packed_control_points, base + 2).xyz;
    p3 = texelFetch(ls_packed_control_points, base + 3).xyz;
}
