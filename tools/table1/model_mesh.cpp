#include "model_mesh.h"

#include <memory>
#include <vector>

#include <glm/geometric.hpp>

#include <latticeskin/anim/instance.h>
#include <latticeskin/anim/pose.h>

namespace latticeskin::table1 {

Result<scenarios::TriangleMesh> static_mesh(const anim::Model& model) {
    anim::ModelInstance instance(std::make_shared<const anim::Model>(model));
    anim::reset_to_rest(model, instance.pose());
    instance.update_matrices();
    scenarios::TriangleMesh mesh;
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& source = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < source.primitives.size(); ++p) {
            const anim::Primitive& primitive = source.primitives[p];
            if (!primitive.drawn()) continue;
            const std::size_t n = primitive.vertex_count();
            latticeskin::Vector<glm::vec3> positions(n), normals(primitive.normals.empty() ? 0 : n);
            LATTICESKIN_RETURN_IF_ERROR(instance.deform(mi, p, positions, normals));
            if (primitive.normals.empty()) {  // area-weighted face normals
                normals.assign(n, glm::vec3(0.0f));
                for (std::size_t i = 0; i + 2 < primitive.indices.size(); i += 3) {
                    const std::uint32_t a = primitive.indices[i], b = primitive.indices[i + 1],
                                        c = primitive.indices[i + 2];
                    const glm::vec3 face =
                        glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
                    normals[a] += face;
                    normals[b] += face;
                    normals[c] += face;
                }
                for (glm::vec3& normal : normals) {
                    const float length = glm::length(normal);
                    normal = length > 0.0f ? normal / length : glm::vec3(0.0f, 1.0f, 0.0f);
                }
            }
            scenarios::TriangleMesh part;
            part.positions = std::move(positions);
            part.normals = std::move(normals);
            part.uvs = primitive.uv0.empty() ? latticeskin::Vector<glm::vec2>(n, glm::vec2(0.0f))
                                             : primitive.uv0;
            part.indices = primitive.indices;
            mesh.append(part);
        }
    }
    if (mesh.indices.empty()) return invalid_data("the model draws no triangles");
    return mesh;
}

}  // namespace latticeskin::table1
