// libFuzzer target: the API of a playing character, driven by random sequences of calls (the
// input is a byte program: an opcode, then its arguments as raw bytes, so times, speeds,
// weights and thresholds take every float, NaN, infinities and negatives included, and indices
// and layer handles any value). After every call: a refused call changed nothing (the
// animator's layers, the level of detail, the control points, the refinement's output); after
// every accepted call the layers' times, speeds and weights are finite, and after every
// accepted frame the control points and the CPU-deformed vertices (refined ones too) are finite
// and inside bounds(). The asset is the bending tube of fuzz::bake_model(), refining.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include <latticeskin/character/character.h>
#include <latticeskin/offline/character_builder.h>

#include "fuzz_support.h"

namespace {

using namespace latticeskin;

// The input read as arguments; past its end every read gives zeros.
struct Program {
    std::span<const std::uint8_t> bytes;
    std::size_t at = 0;
    bool done() const { return at >= bytes.size(); }
    std::uint8_t u8() { return at < bytes.size() ? bytes[at++] : 0; }
    std::uint32_t u32() {
        std::uint32_t v = 0;
        for (int k = 0; k < 4; ++k)
            v |= std::uint32_t(u8()) << (8 * k);
        return v;
    }
    float f32() {
        const std::uint32_t bits = u32();
        float v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
    }
};

const std::shared_ptr<const character::CharacterAsset>& shared_asset() {
    static const std::shared_ptr<const character::CharacterAsset> asset = [] {
        character::CharacterOptions options;
        options.lattice.resolution = lattice::LatticeDims{4, 6, 4};
        options.refine.threshold = 1e-3;
        Result<character::CharacterAsset> built =
            offline::build_character(fuzz::bake_model(), options);
        if (!built) fuzz::finding("the fuzz asset does not build: " + built.status().message());
        return std::make_shared<const character::CharacterAsset>(std::move(built).value());
    }();
    return asset;
}

bool finite(std::span<const glm::vec3> points) {
    return std::all_of(points.begin(), points.end(), [](const glm::vec3& p) {
        return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    });
}

// Bitwise, so that a NaN (itself a finding, see finite_layers) compares equal to itself.
bool same_float(float a, float b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

bool finite_layers(std::span<const anim::LayerState> layers) {
    return std::all_of(layers.begin(), layers.end(), [](const anim::LayerState& l) {
        return std::isfinite(l.time) && std::isfinite(l.speed) && std::isfinite(l.weight) &&
               std::isfinite(l.target_weight) && std::isfinite(l.fade_rate);
    });
}

bool same_layers(std::span<const anim::LayerState> a, std::span<const anim::LayerState> b) {
    const auto same = [](const anim::LayerState& x, const anim::LayerState& y) {
        return x.handle == y.handle && x.clip == y.clip && same_float(x.time, y.time) &&
               same_float(x.speed, y.speed) && x.wrap == y.wrap && x.mode == y.mode &&
               same_float(x.weight, y.weight) && same_float(x.target_weight, y.target_weight) &&
               same_float(x.fade_rate, y.fade_rate) && x.fading_out == y.fading_out &&
               x.reversed == y.reversed && x.finished == y.finished && x.masked == y.masked;
    };
    return std::equal(a.begin(), a.end(), b.begin(), b.end(), same);
}

bool same_lod(const character::RefinementLod& a, const character::RefinementLod& b) {
    return a.mode == b.mode && a.threshold == b.threshold &&
           a.min_screen_diagonal == b.min_screen_diagonal && a.hysteresis == b.hysteresis &&
           a.max_depth == b.max_depth && a.evaluation_budget == b.evaluation_budget;
}

// What a refused call must leave as it was.
struct Snapshot {
    std::vector<anim::LayerState> layers;
    character::RefinementLod lod;
    std::vector<glm::vec3> control_points;
    std::vector<std::uint32_t> indices;  // the refinement's output triangles
    bool refining = false;

    explicit Snapshot(const character::CharacterInstance& instance)
        : layers(instance.animation().animator().layers().begin(),
                 instance.animation().animator().layers().end()),
          lod(instance.refinement_lod()),
          refining(instance.refining()) {
        const auto points = instance.control_points(0);
        control_points.assign(points.begin(), points.end());
        if (const refine::RefineInstance* r = instance.refinement(0))
            indices.assign(r->indices().begin(), r->indices().end());
    }
    bool operator==(const Snapshot& o) const {
        return same_layers(layers, o.layers) && same_lod(lod, o.lod) &&
               std::equal(control_points.begin(), control_points.end(), o.control_points.begin(),
                          o.control_points.end(),
                          [](const glm::vec3& a, const glm::vec3& b) {
                              return std::memcmp(&a, &b, sizeof a) == 0;
                          }) &&
               indices == o.indices && refining == o.refining;
    }
};

// After an accepted frame: finite control points; every drawn primitive deforms to finite
// positions inside bounds() (a relative 1e-5 of the bounds' extent for rounding).
void check_frame(character::CharacterInstance& instance) {
    const character::CharacterAsset& asset = instance.asset();
    for (std::uint32_t sl = 0; sl < asset.skeleton_lattices().size(); ++sl) {
        if (!finite(instance.control_points(sl)))
            fuzz::finding("an accepted update left non-finite control points");
    }
    const lattice::AabbF box = instance.bounds();
    const glm::vec3 slack = 1e-5f * glm::max(box.extent(), glm::vec3(1.0f));
    const auto inside = [&](std::span<const glm::vec3> points) {
        return std::all_of(points.begin(), points.end(), [&](const glm::vec3& p) {
            return glm::all(glm::greaterThanEqual(p, box.min - slack)) &&
                   glm::all(glm::lessThanEqual(p, box.max + slack));
        });
    };
    const anim::Model& model = asset.model();
    std::vector<glm::vec3> positions, normals;
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[mi].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            if (!mesh.primitives[p].drawn()) continue;
            positions.resize(mesh.primitives[p].vertex_count());
            normals.resize(positions.size());
            if (!instance.deform(mi, p, positions, normals).ok())
                fuzz::finding("an instance fails to deform after an accepted update");
            if (!finite(positions)) fuzz::finding("an accepted update deforms to non-finite");
            if (!inside(positions)) fuzz::finding("a deformed vertex lies outside bounds()");
            const std::int32_t lp = asset.lattice_primitive(mi, p);
            const refine::RefineInstance* refined =
                lp < 0 ? nullptr : instance.refinement(std::uint32_t(lp));
            if (refined == nullptr) continue;
            positions.resize(refined->vertex_count());
            normals.resize(positions.size());
            if (!instance.deform_refined(mi, std::uint32_t(lp), positions, normals).ok())
                fuzz::finding("an instance fails to deform its refinement");
            if (!finite(positions)) fuzz::finding("a refinement deforms to non-finite");
            if (!inside(positions)) fuzz::finding("a refined vertex lies outside bounds()");
        }
    }
}

anim::LayerHandle handle(const anim::Animator& animator, Program& in) {
    const std::uint8_t pick = in.u8();
    const auto layers = animator.layers();
    if (pick < layers.size()) return layers[pick].handle;
    return {pick, in.u32()};  // most likely stale or never issued
}

anim::WrapMode wrap(Program& in) {
    return static_cast<anim::WrapMode>(in.u8() % 4);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Result<character::CharacterInstance> created =
        character::CharacterInstance::create(shared_asset());
    if (!created) fuzz::finding("the asset makes no instance: " + created.status().message());
    character::CharacterInstance& instance = *created;
    anim::Animator& animator = instance.animation().animator();
    Program in{{data, size}};
    for (int call = 0; call < 64 && !in.done(); ++call) {
        const Snapshot before(instance);
        const std::uint8_t op = in.u8() % 14;
        Status status;
        bool frame = false;    // a call that runs the frame
        bool valid_dt = true;  // a frame's dt finite and >= 0: the frame must then play
        const auto dt = [&] {
            const float value = in.f32();
            valid_dt = std::isfinite(value) && value >= 0.0f;
            return value;
        };
        switch (op) {
            case 0: status = instance.update(dt()), frame = true; break;
            case 1: status = instance.evaluate(), frame = true; break;
            case 2: status = instance.update_from_matrices(dt()), frame = true; break;
            case 3: {
                const std::uint32_t clip = in.u8();
                const anim::WrapMode w = wrap(in);
                const float speed = in.f32();
                status = animator.play(clip, w, speed, in.f32());
                break;
            }
            case 4: {
                const std::uint32_t clip = in.u8();
                const float duration = in.f32();
                const anim::WrapMode w = wrap(in);
                status = animator.cross_fade(clip, duration, w, in.f32());
                break;
            }
            case 5: {
                anim::ClipLayer layer;
                layer.clip = in.u8();
                layer.time = in.f32();
                layer.speed = in.f32();
                layer.wrap = wrap(in);
                layer.weight = in.f32();
                layer.mode = in.u8() % 2 ? anim::LayerMode::additive : anim::LayerMode::blend;
                status = animator.add_layer(layer, in.f32()).status();
                break;
            }
            case 6: {
                const anim::LayerHandle h = handle(animator, in);
                status = animator.set_speed(h, in.f32());
                break;
            }
            case 7: {
                const anim::LayerHandle h = handle(animator, in);
                const float weight = in.f32();
                status = animator.set_weight(h, weight, in.f32());
                break;
            }
            case 8: {
                const anim::LayerHandle h = handle(animator, in);
                status = animator.set_time(h, in.f32());
                break;
            }
            case 9: {
                const anim::LayerHandle h = handle(animator, in);
                status = animator.stop(h, in.f32());
                break;
            }
            case 10: {
                character::RefinementLod lod;
                lod.mode = static_cast<character::RefinementLod::Mode>(in.u8() % 4);
                lod.threshold = in.f32();
                lod.min_screen_diagonal = in.f32();
                lod.hysteresis = in.f32();
                lod.max_depth = in.u8();
                lod.evaluation_budget = in.u32() % 4096;
                status = instance.set_refinement_lod(lod);
                break;
            }
            case 11: status = instance.set_pixels_per_unit(in.f32()); break;
            case 12: status = animator.enable_root_motion(in.u8(), in.u8() % 2 == 0); break;
            case 13: status = animator.advance(in.f32()); break;
        }
        if (!status.ok()) {
            if (status.message().empty()) fuzz::finding("a refusal without a message");
            // The animator's inputs are all checked, so a frame of a well-formed asset with a
            // valid dt has nothing to refuse.
            if (frame && valid_dt) fuzz::finding("a frame was refused: " + status.message());
            if (!(Snapshot(instance) == before)) {
                fuzz::finding("a refused call (op " + std::to_string(op) + ": " + status.message() +
                              ") changed the instance");
            }
            continue;
        }
        if (!finite_layers(animator.layers()))
            fuzz::finding("an accepted call (op " + std::to_string(op) +
                          ") left a layer non-finite");
        if (frame) check_frame(instance);
    }
    return 0;
}
