// latticeskin shader contract: control points in a GL_RGBA32F buffer texture: the uniform
// path's exact values (and arithmetic, ffd_exact.glsl) without the uniform block's size limit.
//
// samplerBuffer ls_control_point_buffer, in rows: texels 3i, 3i+1, 3i+2 hold the 12 floats
// x y z of points i, i+1, i+2, i+3 (the last point repeated past the end), so one x-row of a
// cell is 3 fetches instead of 4 (fetches are what the FFD costs on software rasterisers).
// Set the sampler to the texture unit the deformer is bound at (Renderer::bind_deformer).
// Define LS_CONTROL_POINT_BUFFER_LAYOUT to give it a layout (e.g. Vulkan's layout(set = 0,
// binding = 1)).

#ifndef LS_CONTROL_POINT_BUFFER_LAYOUT
#define LS_CONTROL_POINT_BUFFER_LAYOUT
#endif

LS_CONTROL_POINT_BUFFER_LAYOUT uniform samplerBuffer ls_control_point_buffer;

vec3 ls_control_point(int index) { return texelFetch(ls_control_point_buffer, 3 * index).xyz; }

// Points first .. first + 3 (one x-row of a cell).
void ls_control_row(int first, out vec3 p0, out vec3 p1, out vec3 p2, out vec3 p3) {
    vec4 a = texelFetch(ls_control_point_buffer, 3 * first);
    vec4 b = texelFetch(ls_control_point_buffer, 3 * first + 1);
    vec4 c = texelFetch(ls_control_point_buffer, 3 * first + 2);
    p0 = a.xyz;
    p1 = vec3(a.w, b.xy);
    p2 = vec3(b.zw, c.x);
    p3 = c.yzw;
}

// The storage holds the control points themselves (see ls_storage_point in ffd_packed.glsl).
vec3 ls_storage_point(vec3 sum) { return sum; }
vec3 ls_storage_scale() { return vec3(1.0); }
