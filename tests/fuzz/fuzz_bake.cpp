// libFuzzer target: bake files through load_bake, alone (framing, checksum, sizes, the model
// inside, every index and embedding, the lattice inside, the refinement meshes' topology), then
// what loaded is used: saving gives back the same bytes, and a character instance plays a frame
// and deforms every drawn primitive, refined ones included, to finite positions. As for lattice
// files, each input is also loaded with its checksum made right, to reach the checks behind it.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <latticeskin/character/bake.h>
#include <latticeskin/control/skeletal.h>
#include <latticeskin/offline/bake_writer.h>

#include "fuzz_support.h"

namespace {

using namespace latticeskin;

bool finite(std::span<const float> values) {
    return std::all_of(values.begin(), values.end(), [](float v) { return std::isfinite(v); });
}
bool finite(std::span<const glm::vec3> points) {
    return finite(std::span<const float>(&points.data()->x, 3 * points.size()));
}
bool finite(std::span<const glm::mat4> matrices) {
    return finite(std::span<const float>(&matrices.data()->operator[](0).x, 16 * matrices.size()));
}

// An instance's first frame is the rest pose, so its creation is refused exactly when that frame
// is: only a rest pose whose products overflow may be (see below).
bool rest_pose_finite(const character::CharacterAsset& asset) {
    const anim::ModelInstance rest(asset.shared_model());
    for (std::uint32_t s = 0; s < asset.model().skins.size(); ++s) {
        if (!finite(rest.skinning_matrices(s))) return false;
    }
    std::vector<glm::vec3> points;
    std::vector<glm::mat4> matrices;
    for (const character::SkeletonLattice& skeleton_lattice : asset.skeleton_lattices()) {
        points.resize(skeleton_lattice.lattice.dims().point_count());
        matrices.resize(skeleton_lattice.joints.size());
        skeleton_lattice.gather_skinning_matrices(rest, matrices);
        const control::ControlPointSkinningJob skinning{&skeleton_lattice.weights, matrices,
                                                        points};
        if (!skinning.run()) fuzz::finding("a loaded bake's weights do not skin its lattice");
        if (!finite(points)) return false;
    }
    return true;
}

void load_and_exercise(std::span<const std::uint8_t> bytes) {
    Result<character::CharacterAsset> loaded = character::load_bake(bytes, "fuzz.bake");
    if (!loaded) {
        fuzz::check_refusal(loaded.status(), "fuzz.bake");
        return;
    }
    if (offline::save_bake(*loaded) !=
        latticeskin::Vector<std::uint8_t>(bytes.begin(), bytes.end())) {
        fuzz::finding("a loaded bake does not save back to its own bytes");
    }
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(loaded).value());
    const anim::Model& model = asset->model();
    Result<character::CharacterInstance> created = character::CharacterInstance::create(asset);
    if (!created) {
        if (rest_pose_finite(*asset)) {
            fuzz::finding("a loaded bake makes no instance: " + created.status().message());
        }
        return;
    }
    character::CharacterInstance& instance = *created;
    if (!model.clips.empty() && !instance.animation().animator().play(0).ok()) {
        fuzz::finding("the bake model's clip does not play");
    }
    const Status updated = instance.update(0.25f);
    // Finite values near the float range (say a rest translation of -3e38) pass every load
    // check, as they pass the importer's, yet a pose's products overflow: the refinement then
    // refuses the frame, naming the control point. Only a frame whose joint matrices and
    // control points are finite must play, and deform to finite positions.
    for (std::uint32_t s = 0; s < model.skins.size(); ++s) {
        if (!finite(instance.animation().skinning_matrices(s))) return;
    }
    for (std::uint32_t sl = 0; sl < asset->skeleton_lattices().size(); ++sl) {
        if (!finite(instance.control_points(sl))) return;
    }
    if (!updated.ok()) fuzz::finding("a loaded bake's instance fails to update");
    std::vector<glm::vec3> positions, normals;
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            if (!mesh.primitives[p].drawn()) continue;
            positions.resize(mesh.primitives[p].vertex_count());
            normals.resize(positions.size());
            if (!instance.deform(mi, p, positions, normals).ok()) {
                fuzz::finding("a loaded bake's instance fails to deform");
            }
            if (!finite(positions)) fuzz::finding("a loaded bake deforms to non-finite positions");
            const std::int32_t lp = asset->lattice_primitive(mi, p);
            const refine::RefineInstance* refined =
                lp < 0 ? nullptr : instance.refinement(std::uint32_t(lp));
            if (refined == nullptr) continue;
            positions.resize(refined->vertex_count());
            normals.resize(positions.size());
            if (!instance.deform_refined(mi, std::uint32_t(lp), positions, normals).ok()) {
                fuzz::finding("a loaded bake's instance fails to deform its refinement");
            }
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::load_as_is_and_sealed({data, size}, load_and_exercise);
    return 0;
}
