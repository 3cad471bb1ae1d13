// latticeskin shader contract: linear blend skinning with 4 influences (the directly skinned
// vertices of a character, and the skinned half of blended ones). Needs no lattice piece.
//
// Vertex inputs: uvec4 joints (location 6, GL_UNSIGNED_SHORT), vec4 weights (location 7,
// summing to 1), with the rest position and normal (locations 0, 1).
// Block LatticeskinJoints (std140): mat4 ls_joint_matrices[LS_JOINT_CAPACITY], the skinning
// matrices (model space, inverse bind applied) of the skin the joint indices refer to.
// LS_JOINT_CAPACITY must be defined before this piece; it is Renderer::joint_capacity() (the
// size every DeformerBuffers allocates). Bind the block to the deformer's joint binding point
// (Renderer::bind_deformer). Define LS_JOINTS_LAYOUT to replace the default layout(std140).

#ifndef LS_JOINTS_LAYOUT
#define LS_JOINTS_LAYOUT layout(std140)
#endif

LS_JOINTS_LAYOUT uniform LatticeskinJoints {
    mat4 ls_joint_matrices[LS_JOINT_CAPACITY];
};

mat4 ls_skin_matrix(uvec4 joints, vec4 weights) {
    return weights.x * ls_joint_matrices[joints.x] + weights.y * ls_joint_matrices[joints.y] +
           weights.z * ls_joint_matrices[joints.z] + weights.w * ls_joint_matrices[joints.w];
}

vec3 ls_skin_position(uvec4 joints, vec4 weights, vec3 position) {
    return (ls_skin_matrix(joints, weights) * vec4(position, 1.0)).xyz;
}

// Skinned position (returned) and unit normal (through the blended matrix's upper 3x3, as
// glTF viewers do).
vec3 ls_skin(uvec4 joints, vec4 weights, vec3 position, vec3 normal, out vec3 skinned_normal) {
    mat4 skin = ls_skin_matrix(joints, weights);
    skinned_normal = normalize(mat3(skin) * normal);
    return (skin * vec4(position, 1.0)).xyz;
}
