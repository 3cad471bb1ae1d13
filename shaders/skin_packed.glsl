// latticeskin shader contract: linear blend skinning for instanced draws of an InstanceBatch
// (needs instances.glsl; replaces skin.glsl there). Inputs and functions as in skin.glsl, but
// every instance has its own joint matrices:
// samplerBuffer ls_instance_joints (GL_RGBA32F): instance k's joint j is the affine 3x4 matrix
// whose rows are texels 3 * (k * joint_count + j) + 0..2 (the skinning matrix's first three
// rows). joint_count is the loose uniform ls_instance_joint_count unless
// LS_INSTANCE_JOINT_COUNT is defined. Define LS_INSTANCE_JOINTS_LAYOUT to give the sampler a
// layout.

#ifndef LS_INSTANCE_JOINT_COUNT
uniform int ls_instance_joint_count;
#define LS_INSTANCE_JOINT_COUNT ls_instance_joint_count
#endif
#ifndef LS_INSTANCE_JOINTS_LAYOUT
#define LS_INSTANCE_JOINTS_LAYOUT
#endif

LS_INSTANCE_JOINTS_LAYOUT uniform samplerBuffer ls_instance_joints;

// Row r of the weighted sum of the four joints' matrices.
vec4 ls_blended_row(ivec4 first, vec4 weights, int r) {
    return weights.x * texelFetch(ls_instance_joints, first.x + r) +
           weights.y * texelFetch(ls_instance_joints, first.y + r) +
           weights.z * texelFetch(ls_instance_joints, first.z + r) +
           weights.w * texelFetch(ls_instance_joints, first.w + r);
}

mat4 ls_skin_matrix(uvec4 joints, vec4 weights) {
    ivec4 first = 3 * (ls_instance * LS_INSTANCE_JOINT_COUNT + ivec4(joints));
    return transpose(mat4(ls_blended_row(first, weights, 0), ls_blended_row(first, weights, 1),
                          ls_blended_row(first, weights, 2), vec4(0.0, 0.0, 0.0, 1.0)));
}

vec3 ls_skin_position(uvec4 joints, vec4 weights, vec3 position) {
    return (ls_skin_matrix(joints, weights) * vec4(position, 1.0)).xyz;
}

vec3 ls_skin(uvec4 joints, vec4 weights, vec3 position, vec3 normal, out vec3 skinned_normal) {
    mat4 skin = ls_skin_matrix(joints, weights);
    skinned_normal = normalize(mat3(skin) * normal);
    return (skin * vec4(position, 1.0)).xyz;
}
