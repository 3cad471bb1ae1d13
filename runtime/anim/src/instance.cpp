#include "latticeskin/anim/instance.h"

#include <algorithm>
#include <cassert>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "latticeskin/anim/local_to_model.h"
#include "latticeskin/anim/skinning.h"

namespace latticeskin::anim {

ModelInstance::ModelInstance(std::shared_ptr<const Model> model, std::uint32_t max_layers,
                             std::uint32_t max_events)
    : model_(std::move(model)),
      animator_(model_, max_layers, max_events),
      pose_(make_rest_pose(*model_)) {
    model_matrices_.resize(model_->skeleton.joint_count(), glm::mat4(1.0f));
    std::uint32_t total = 0;
    for (const Skin& skin : model_->skins) {
        first_skinning_matrix_.push_back(total);
        total += skin.joint_count();
    }
    skinning_matrices_.resize(total, glm::mat4(1.0f));
    std::size_t morphed_vertices = 0;
    for (const Mesh& mesh : model_->meshes) {
        if (mesh.morph_target_count() == 0) continue;
        for (const Primitive& primitive : mesh.primitives) {
            morphed_vertices = std::max<std::size_t>(morphed_vertices, primitive.vertex_count());
        }
    }
    morphed_positions_.resize(morphed_vertices);
    morphed_normals_.resize(morphed_vertices);
    update_matrices();
}

Status ModelInstance::update(float dt) {
    LATTICESKIN_RETURN_IF_ERROR(animator_.advance(dt));
    evaluate();
    return {};
}

void ModelInstance::evaluate() {
    // The pose has the model's sizes since construction.
    const Status evaluated = animator_.evaluate(pose_);
    assert(evaluated.ok());
    (void)evaluated;
    update_model_matrices();
    if (hook_ != nullptr) hook_->apply(*this);
    update_skinning_matrices();
}

void ModelInstance::update_matrices() {
    update_model_matrices();
    update_skinning_matrices();
}

void ModelInstance::update_model_matrices(std::uint32_t from) {
    const LocalToModelJob job{model_->skeleton.parents, pose_.locals, model_matrices_,
                              std::min(from, model_->skeleton.joint_count())};
    const bool computed = job.run();
    assert(computed);
    (void)computed;
}

void ModelInstance::update_skinning_matrices() {
    for (std::size_t s = 0; s < model_->skins.size(); ++s) {
        const Skin& skin = model_->skins[s];
        const SkinningMatricesJob job{
            &skin, model_matrices_,
            std::span<glm::mat4>(skinning_matrices_.data() + first_skinning_matrix_[s],
                                 skin.joint_count())};
        const bool computed = job.run();  // the model passed Model::validate()
        assert(computed);
        (void)computed;
    }
}

std::span<const glm::mat4> ModelInstance::skinning_matrices(std::uint32_t skin) const {
    if (skin >= model_->skins.size()) return {};
    return {skinning_matrices_.data() + first_skinning_matrix_[skin],
            model_->skins[skin].joint_count()};
}

std::span<const float> ModelInstance::morph_weights(std::uint32_t mesh_instance) const {
    if (mesh_instance >= model_->mesh_instances.size()) return {};
    const MeshInstance& instance = model_->mesh_instances[mesh_instance];
    return {pose_.morph_weights.data() + instance.first_morph_weight,
            model_->meshes[instance.mesh].morph_target_count()};
}

Status ModelInstance::deform(std::uint32_t mesh_instance, std::uint32_t primitive_index,
                             std::span<glm::vec3> positions, std::span<glm::vec3> normals) {
    if (mesh_instance >= model_->mesh_instances.size()) {
        return invalid_argument(format("mesh instance %u out of range", mesh_instance));
    }
    const MeshInstance& instance = model_->mesh_instances[mesh_instance];
    const Mesh& mesh = model_->meshes[instance.mesh];
    if (primitive_index >= mesh.primitives.size()) {
        return invalid_argument(format("primitive %u out of range (mesh %u has %zu)",
                                       primitive_index, instance.mesh, mesh.primitives.size()));
    }
    const Primitive& primitive = mesh.primitives[primitive_index];
    const std::size_t n = primitive.vertex_count();
    const bool with_normals = !normals.empty();
    if (positions.size() != n ||
        (with_normals && (normals.size() != n || primitive.normals.empty()))) {
        return invalid_argument(format(
            "deform: %zu positions and %zu normals for %zu vertices (%s)", positions.size(),
            normals.size(), n, primitive.normals.empty() ? "no rest normals" : "with normals"));
    }

    const MorphedVertices source =
        morph_primitive(primitive, morph_weights(mesh_instance), with_normals, morphed_positions_,
                        morphed_normals_);
    if (instance.skin >= 0) {
        skin_primitive(primitive, source, skinning_matrices(std::uint32_t(instance.skin)),
                       positions, normals);
        return {};
    }

    const glm::mat4& matrix = model_matrices_[instance.joint];
    for (std::size_t v = 0; v < n; ++v)
        positions[v] = glm::vec3(matrix * glm::vec4(source.positions[v], 1.0f));
    if (!with_normals) return {};
    const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(matrix)));
    for (std::size_t v = 0; v < n; ++v) {
        const glm::vec3 normal = normal_matrix * source.normals[v];
        const float length = glm::length(normal);
        normals[v] = length > 0.0f ? normal / length : normal;
    }
    return {};
}

}  // namespace latticeskin::anim
