// Lambert lighting of a glTF material under one directional light, plus a constant ambient
// term and the emissive colour: base = factor * texture * vertex colour, emissive = factor *
// texture (linear; the textures are GL_SRGB8_ALPHA8, so sampling decodes them), two-sided
// normals, alpha by the glTF alpha mode.

in vec3 v_normal;
in vec2 v_uv;
in vec2 v_uv1;
in vec4 v_color;

uniform mat3 u_normal_matrix;   // model -> world, for normals
uniform vec3 u_light_direction;  // world space, towards the light, unit length
uniform vec4 u_base_color;
uniform sampler2D u_base_color_texture;  // 1x1 white when the material has none
uniform int u_base_color_texcoord;       // 0: v_uv, 1: v_uv1
uniform int u_vertex_colors;             // 1: the mesh has COLOR_0
uniform vec3 u_emissive;
uniform sampler2D u_emissive_texture;  // 1x1 white when the material has none
uniform int u_emissive_texcoord;       // 0: v_uv, 1: v_uv1
uniform int u_alpha_mode;  // 0 opaque, 1 mask, 2 blend (renderer.h's AlphaMode)
uniform float u_alpha_cutoff;

out vec4 o_color;

void main() {
    vec3 normal = normalize(u_normal_matrix * v_normal) * (gl_FrontFacing ? 1.0 : -1.0);
    float diffuse = max(dot(normal, u_light_direction), 0.0);
    vec4 base = u_base_color * texture(u_base_color_texture, u_base_color_texcoord == 1 ? v_uv1 : v_uv);
    if (u_vertex_colors == 1) base *= v_color;
    if (u_alpha_mode == 1 && base.a < u_alpha_cutoff) discard;
    vec3 emissive = u_emissive * texture(u_emissive_texture, u_emissive_texcoord == 1 ? v_uv1 : v_uv).rgb;
    vec3 lit = base.rgb * (0.25 + 0.75 * diffuse) + emissive;
    o_color = vec4(ls_encode_srgb(lit), u_alpha_mode == 2 ? base.a : 1.0);
}
