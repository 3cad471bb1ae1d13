// latticeskin shader contract: control points in a std140 uniform block (the reference path).
//
// Block LatticeskinControlPoints: vec4 ls_control_points[LS_CONTROL_POINT_CAPACITY], point i at
// element i (xyz; w unused). LS_CONTROL_POINT_CAPACITY must be defined before this piece; it is
// Renderer::uniform_capacity() (min(GL_MAX_UNIFORM_BLOCK_SIZE, 64 KiB) / 16), the size every
// DeformerBuffers allocates, so bind the whole buffer. Bind the block to the binding point the
// deformer is bound at (glUniformBlockBinding; Renderer::bind_deformer). Define
// LS_CONTROL_POINTS_LAYOUT to replace the default layout(std140) (e.g. Vulkan's
// layout(std140, set = 0, binding = 0)).

#ifndef LS_CONTROL_POINTS_LAYOUT
#define LS_CONTROL_POINTS_LAYOUT layout(std140)
#endif

LS_CONTROL_POINTS_LAYOUT uniform LatticeskinControlPoints {
    vec4 ls_control_points[LS_CONTROL_POINT_CAPACITY];
};

vec3 ls_control_point(int index) { return ls_control_points[index].xyz; }

// Points first .. first + 3 (one x-row of a cell).
void ls_control_row(int first, out vec3 p0, out vec3 p1, out vec3 p2, out vec3 p3) {
    p0 = ls_control_points[first].xyz;
    p1 = ls_control_points[first + 1].xyz;
    p2 = ls_control_points[first + 2].xyz;
    p3 = ls_control_points[first + 3].xyz;
}

// The storage holds the control points themselves (see ls_storage_point in ffd_packed.glsl).
vec3 ls_storage_point(vec3 sum) { return sum; }
vec3 ls_storage_scale() { return vec3(1.0); }
