// Reading the independent reference deformations in ../shared/assets/reference/ (format in
// its README) and measuring how far one of our deformation paths is from them. Used by the
// conformance tests and by latticeskin-bench; not part of the runtime.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <latticeskin/anim/model.h>
#include <latticeskin/character/character.h>
#include <latticeskin/common/status.h>
#include "latticeskin/common/memory.h"

namespace latticeskin::reference {

struct MeshPositions {
    std::uint32_t node = 0;  // source node index
    std::uint32_t mesh = 0;
    std::uint32_t primitive = 0;
    bool skinned = false;
    Vector<glm::dvec3> positions;  // world space
};

struct NodeMatrix {
    std::uint32_t node = 0;
    glm::dmat4 matrix{1.0};
};

struct Frame {
    double time = 0.0;
    Vector<MeshPositions> meshes;
    Vector<NodeMatrix> joints;
    Vector<NodeMatrix> nodes;
};

struct File {
    std::filesystem::path path;
    std::string model;  // relative to ../shared/assets/gltf/
    int anim = -1;      // clip index, -1 for the rest pose
    double duration = 0.0;
    Vector<Frame> frames;

    // Diagonal of the bounding box of every position at the first time (the README's scale).
    double diagonal() const;
};

Result<File> load(const std::filesystem::path& path);

// Every reference file under `folder` (e.g. ../shared/assets/reference/CesiumMan), sorted.
Vector<std::filesystem::path> files_in(const std::filesystem::path& folder);

// The mesh instance drawing `mesh` on source node `node`, or -1.
std::int64_t find_mesh_instance(const anim::Model& model, std::uint32_t node, std::uint32_t mesh);

struct Deviation {
    double max = 0.0;     // largest vertex distance / diagonal
    double sum_sq = 0.0;  // sum of (distance / diagonal)^2
    std::size_t count = 0;

    double rms() const;
    void add(const Deviation& other);
    // Adds the distances of `positions` from `reference` (the same count), over `diagonal`.
    void add(std::span<const glm::vec3> positions, std::span<const glm::dvec3> reference,
             double diagonal);
};

// For every frame of `file` that `frames` accepts (empty: all): pose(clip, time) sets the pose,
// then deform(mesh instance, primitive, positions) fills each referenced primitive's
// positions; returns the deviation over those primitives (skinned ones only, or all).
using PoseFunction = std::function<void(int clip, double time)>;
using DeformFunction = std::function<Status(std::uint32_t mesh_instance, std::uint32_t primitive,
                                            std::span<glm::vec3> positions)>;
using FrameFilter = std::function<bool(const File& file, const Frame& frame)>;
Result<Deviation> compare_positions(const File& file, const anim::Model& model,
                                    const PoseFunction& pose, const DeformFunction& deform,
                                    bool skinned_only, const FrameFilter& frames = {});

// The lattice path of `character` (no refinement) against every reference file in `folder`
// (the frames `frames` accepts), skinned primitives only: the fidelity figures of the skeletal
// lattice.
Result<Deviation> lattice_fidelity(character::CharacterInstance& character,
                                   const std::filesystem::path& folder,
                                   const FrameFilter& frames = {});

}  // namespace latticeskin::reference
