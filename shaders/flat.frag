// One linear colour: the cage and the wireframe overlay.

uniform vec4 u_color;

out vec4 o_color;

void main() { o_color = vec4(ls_encode_srgb(u_color.rgb), u_color.a); }
