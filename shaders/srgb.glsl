// Linear colour to sRGB (IEC 61966-2-1's closed form), for the renderer's fragment stages: they
// write encoded colour into a plain UNORM framebuffer, so every image the samples save and every
// window shows it the same way, whatever the framebuffer's format.

vec3 ls_encode_srgb(vec3 linear) {
    vec3 c = clamp(linear, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
