#include "latticeskin/offline/fem_body_builder.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>

#include <glm/matrix.hpp>

#include "latticeskin/lattice/embed.h"
#include "latticeskin/offline/dmffd_builder.h"

namespace latticeskin::offline {

Result<control::FemBody> build_fem_body(const lattice::Lattice& lattice,
                                        std::span<const glm::dvec3> nodes,
                                        std::span<const control::Tetrahedron> tetrahedra,
                                        std::span<const std::uint32_t> pinned,
                                        const control::FemParams& params,
                                        const DmffdOptions& dmffd_options) {
    // FemBody::create checks everything else (and embeds the nodes again for itself); the
    // solver needs finite nodes inside the lattice.
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (!std::isfinite(nodes[i].x) || !std::isfinite(nodes[i].y) || !std::isfinite(nodes[i].z))
            return invalid_argument(format("FEM: node %zu is not finite", i));
    }
    Vector<lattice::Embedding> embeddings(nodes.size());
    Result<lattice::EmbedStats> embedded = lattice::embed_points(lattice, nodes, embeddings);
    if (!embedded) return Status(embedded.status()).with_context("FEM: ");
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (!embeddings[i].inside()) {
            return invalid_argument(format("FEM: node %zu at (%g, %g, %g) is outside the lattice",
                                           i, nodes[i].x, nodes[i].y, nodes[i].z));
        }
    }
    Result<control::DmffdSolver> solver = build_dmffd_solver(
        lattice.dims(), std::span<const lattice::Embedding>(embeddings), dmffd_options);
    if (!solver) return Status(solver.status()).with_context("FEM: retargeting the nodes: ");
    return control::FemBody::create(lattice, nodes, tetrahedra, pinned, params,
                                    std::move(solver).value());
}

Result<control::FemBody> build_character_fem_body(const character::CharacterAsset& asset,
                                                  std::uint32_t skeleton_lattice,
                                                  const CharacterFemOptions& options) {
    if (skeleton_lattice >= asset.skeleton_lattices().size()) {
        return invalid_argument(format("FEM body: skeleton lattice %u, the character has %zu",
                                       skeleton_lattice, asset.skeleton_lattices().size()));
    }
    if (!(std::isfinite(options.pin_radius) && options.pin_radius >= 0.0 &&
          std::isfinite(options.cubes_per_cell) && options.cubes_per_cell > 0.0)) {
        return invalid_argument(
            format("FEM body: pin radius %g must be finite and >= 0, cubes per cell %g finite "
                   "and > 0",
                   options.pin_radius, options.cubes_per_cell));
    }
    const character::SkeletonLattice& sl = asset.skeleton_lattices()[skeleton_lattice];
    const anim::Model& model = asset.model();

    // The skin's surface in bind space: every drawn primitive on this lattice.
    Vector<glm::vec3> positions;
    Vector<std::uint32_t> indices;
    for (const character::LatticePrimitive& lp : asset.primitives()) {
        if (lp.skeleton_lattice != skeleton_lattice) continue;
        const anim::Primitive& primitive = model.meshes[lp.mesh].primitives[lp.primitive];
        const auto base = static_cast<std::uint32_t>(positions.size());
        positions.insert(positions.end(), primitive.positions.begin(), primitive.positions.end());
        for (const std::uint32_t i : primitive.indices)
            indices.push_back(base + i);
    }
    lattice::Aabb surface;
    for (const std::uint32_t i : indices)
        surface.extend(glm::dvec3(positions[i]));
    const glm::dvec3 cell =
        sl.lattice.region_bounds().extent() / glm::dvec3(sl.lattice.dims().cells());
    const control::VoxelOptions voxels{
        std::min({cell.x, cell.y, cell.z}) / options.cubes_per_cell / glm::length(surface.extent()),
        options.max_nodes};
    Result<control::TetMesh> mesh = control::voxel_tetrahedra(positions, indices, voxels);
    if (!mesh) {
        return Status(mesh.status())
            .with_context(format("skeleton lattice %u: ", skeleton_lattice));
    }

    // Bones in bind space: from each joint's bind position to each child joint's; a joint
    // without children in the lattice's skins (a hand, a head, a tail) has no next joint to end
    // at, so its bone runs through the centroid of the vertices it influences most, to twice as
    // far (the far end of a limb-like part).
    const std::span<const character::LatticeJoint> joints = sl.joints;
    const auto joint_count = static_cast<std::uint32_t>(joints.size());
    Vector<std::int32_t> lattice_index(model.skeleton.joint_count(), -1);
    for (std::uint32_t j = 0; j < joint_count; ++j)
        lattice_index[joints[j].joint] = static_cast<std::int32_t>(j);
    const auto bind_position = [&](std::uint32_t j) {
        const glm::mat4& inverse_bind =
            model.skins[joints[j].skin].inverse_bind_matrices[joints[j].index];
        return glm::dvec3(glm::inverse(glm::dmat4(inverse_bind))[3]);
    };
    Vector<glm::dvec3> dominated_sum(joint_count, glm::dvec3(0.0));
    Vector<std::size_t> dominated(joint_count, 0);
    for (const character::LatticePrimitive& lp : asset.primitives()) {
        if (lp.skeleton_lattice != skeleton_lattice) continue;
        const anim::Primitive& primitive = model.meshes[lp.mesh].primitives[lp.primitive];
        const anim::SkinInfluences& influences = primitive.influences;
        const std::span<const std::uint32_t> joint_map = sl.joint_map(lp.skin);
        for (std::uint32_t v = 0; v < primitive.vertex_count(); ++v) {
            const std::uint32_t j =
                joint_map[influences.joints[std::size_t(v) * influences.per_vertex]];
            dominated_sum[j] += glm::dvec3(primitive.positions[v]);
            ++dominated[j];
        }
    }
    Vector<control::Segment> bones;
    Vector<std::uint8_t> has_child(joint_count, 0);
    for (std::uint32_t j = 0; j < joint_count; ++j) {
        const std::int32_t parent = model.skeleton.parents[joints[j].joint];
        const std::int32_t parent_in_lattice =
            parent >= 0 ? lattice_index[std::size_t(parent)] : -1;
        if (parent_in_lattice < 0) continue;
        has_child[std::size_t(parent_in_lattice)] = 1;
        bones.push_back({bind_position(std::uint32_t(parent_in_lattice)), bind_position(j)});
    }
    for (std::uint32_t j = 0; j < joint_count; ++j) {
        if (has_child[j]) continue;
        const glm::dvec3 at = bind_position(j);
        const glm::dvec3 centroid = dominated[j] > 0 ? dominated_sum[j] / double(dominated[j]) : at;
        bones.push_back({at, at + 2.0 * (centroid - at)});
    }
    const Vector<std::uint32_t> near =
        control::nodes_near_segments(mesh->nodes, bones, options.pin_radius * sl.diagonal);
    const Vector<std::uint32_t> pinned = control::anchor_free_parts(*mesh, near);
    Result<control::FemBody> body =
        build_fem_body(sl.lattice, mesh->nodes, mesh->tetrahedra, pinned, options.params);
    if (!body) {
        return Status(body.status())
            .with_context(format("skeleton lattice %u: ", skeleton_lattice));
    }
    return body;
}

}  // namespace latticeskin::offline
