// Vertices drawn as uploaded (e.g. deformed on the CPU): the image-parity reference and the
// floor of the vertex stage's cost.

layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 3) in vec2 a_uv;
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
    v_position = a_position;
#ifdef WITH_NORMALS
    v_normal = normalize(a_normal);
    v_uv = a_uv;
    v_uv1 = a_uv1;
    v_color = a_color;
#endif
    gl_Position = u_model_view_projection * vec4(v_position, 1.0);
}
