// The renderer's blend program: vertices between the lattice and direct skinning, ls_blend
// (blend.glsl).

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_lattice_normal;
layout(location = 3) in vec2 a_uv;
layout(location = 4) in uint a_cell;
layout(location = 5) in vec3 a_stu;
layout(location = 6) in uvec4 a_joints;
layout(location = 7) in vec4 a_weights;
layout(location = 8) in float a_blend;
layout(location = 9) in vec4 a_color;  // COLOR_0 (read where the mesh has it)
layout(location = 10) in vec2 a_uv1;

uniform mat4 u_model_view_projection;

out vec3 v_position;
#ifdef WITH_NORMALS
out vec3 v_normal;
out vec2 v_uv;
out vec2 v_uv1;
out vec4 v_color;
#endif

void main() {
#ifdef LS_INSTANCED
    ls_select_instance(gl_InstanceID);
#endif
#ifdef WITH_NORMALS
    v_position = ls_blend(a_cell, a_stu, a_position, a_lattice_normal, a_normal, a_joints,
                          a_weights, a_blend, v_normal);
    v_uv = a_uv;
    v_uv1 = a_uv1;
    v_color = a_color;
#else
    v_position = ls_blend_position(a_cell, a_stu, a_position, a_joints, a_weights, a_blend);
#endif
    gl_Position = u_model_view_projection * vec4(v_position, 1.0);
}
