// The renderer's deform-once program (GL 4.3): one invocation per vertex of a range, the
// contract's function for the variant (DEFORM_LATTICE, DEFORM_DIRECT or DEFORM_BLEND) applied
// to the mesh's streams, read as buffer textures, and the result written to the deformed
// vertex buffer: per vertex slot position xyz then normal xyz.

layout(local_size_x = 64) in;

uniform samplerBuffer u_positions;
uniform samplerBuffer u_normals;
uniform samplerBuffer u_lattice_normals;
uniform usamplerBuffer u_cells;
uniform samplerBuffer u_stu;
uniform usamplerBuffer u_joints;
uniform samplerBuffer u_weights;
uniform samplerBuffer u_blend;
uniform int u_first;
uniform int u_count;

layout(std430, binding = 0) writeonly buffer LatticeskinDeformed {
    float ls_deformed[];
};

void main() {
    int index = int(gl_GlobalInvocationID.x);
    if (index >= u_count) return;
    int v = u_first + index;
    vec3 rest_position = texelFetch(u_positions, v).xyz;
    vec3 normal;
#if defined(DEFORM_LATTICE)
    vec3 position = ls_ffd(texelFetch(u_cells, v).x, texelFetch(u_stu, v).xyz, rest_position,
                           texelFetch(u_lattice_normals, v).xyz, normal);
#elif defined(DEFORM_DIRECT)
    vec3 position = ls_skin(texelFetch(u_joints, v), texelFetch(u_weights, v), rest_position,
                            texelFetch(u_normals, v).xyz, normal);
#else
    vec3 position = ls_blend(texelFetch(u_cells, v).x, texelFetch(u_stu, v).xyz, rest_position,
                             texelFetch(u_lattice_normals, v).xyz, texelFetch(u_normals, v).xyz,
                             texelFetch(u_joints, v), texelFetch(u_weights, v),
                             texelFetch(u_blend, v).x, normal);
#endif
    ls_deformed[6 * v] = position.x;
    ls_deformed[6 * v + 1] = position.y;
    ls_deformed[6 * v + 2] = position.z;
    ls_deformed[6 * v + 3] = normal.x;
    ls_deformed[6 * v + 4] = normal.y;
    ls_deformed[6 * v + 5] = normal.z;
}
