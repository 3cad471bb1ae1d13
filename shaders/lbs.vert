// The renderer's direct skinning program (and the benchmark's baseline): ls_skin (skin.glsl).

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 3) in vec2 a_uv;
layout(location = 6) in uvec4 a_joints;
layout(location = 7) in vec4 a_weights;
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
    v_position = ls_skin(a_joints, a_weights, a_position, a_normal, v_normal);
    v_uv = a_uv;
    v_uv1 = a_uv1;
    v_color = a_color;
#else
    v_position = ls_skin_position(a_joints, a_weights, a_position);
#endif
    gl_Position = u_model_view_projection * vec4(v_position, 1.0);
}
