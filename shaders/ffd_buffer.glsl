// latticeskin shader contract: control points in a GL_RGBA32F buffer texture: the uniform
// path's exact reads (and arithmetic, ffd_exact.glsl) without the uniform block's size limit.
//
// samplerBuffer ls_control_point_buffer: texel i is point i (xyz; w unused). Set the sampler to
// the texture unit the deformer is bound at (Renderer::bind_deformer). Define
// LS_CONTROL_POINT_BUFFER_LAYOUT to give it a layout (e.g. Vulkan's layout(set = 0,
// binding = 1)).

#ifndef LS_CONTROL_POINT_BUFFER_LAYOUT
#define LS_CONTROL_POINT_BUFFER_LAYOUT
#endif

LS_CONTROL_POINT_BUFFER_LAYOUT uniform samplerBuffer ls_control_point_buffer;

vec3 ls_control_point(int index) { return texelFetch(ls_control_point_buffer, index).xyz; }

// Points first .. first + 3 (one x-row of a cell).
void ls_control_row(int first, out vec3 p0, out vec3 p1, out vec3 p2, out vec3 p3) {
    p0 = texelFetch(ls_control_point_buffer, first).xyz;
    p1 = texelFetch(ls_control_point_buffer, first + 1).xyz;
    p2 = texelFetch(ls_control_point_buffer, first + 2).xyz;
    p3 = texelFetch(ls_control_point_buffer, first + 3).xyz;
}

// The storage holds the control points themselves (see ls_storage_point in ffd_packed.glsl).
vec3 ls_storage_point(vec3 sum) { return sum; }
vec3 ls_storage_scale() { return vec3(1.0); }
