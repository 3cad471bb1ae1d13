// Offline set-up of a CharacterAsset: lattice fit, embedding, coefficients, vertex classes.
#include "latticeskin/offline/character_builder.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "character_internal.h"
#include "latticeskin/anim/skinning.h"
#include "latticeskin/lattice/embed.h"
#include "latticeskin/offline/generators.h"
#include "latticeskin/offline/refine_mesh_builder.h"
#include "latticeskin/offline/skeletal_fit.h"
#include "latticeskin/refine/refine_instance.h"

namespace latticeskin::offline {

using character::CharacterAsset;
using character::CharacterAssetAccess;
using character::CharacterOptions;
using character::LatticeFitOptions;
using character::RefinementPeaks;
using character::SkeletonLattice;
using character::StoredPrimitive;

Result<lattice::Lattice> fit_box_lattice(const lattice::Aabb& bounds,
                                         const LatticeFitOptions& options) {
    if (bounds.empty()) return invalid_argument("lattice fit: no vertices to fit around");
    const double diagonal = glm::length(bounds.extent());
    if (!(diagonal > 0.0) || !std::isfinite(diagonal)) {
        return invalid_argument("lattice fit: the vertices' bounds have no extent");
    }
    LATTICESKIN_RETURN_IF_ERROR(character::validate(options));
    // A flat mesh (e.g. a plane) still needs a region of positive depth: every axis spans at
    // least one target cell.
    lattice::Aabb region = bounds;
    const double margin = options.margin * diagonal;
    for (int axis = 0; axis < 3; ++axis) {
        const double grow =
            std::max(margin, 0.5 * (options.cell_size * diagonal - bounds.extent()[axis]));
        region.min[axis] -= grow;
        region.max[axis] += grow;
    }
    if (options.resolution) return make_box_lattice(region, *options.resolution);

    if (options.max_control_points < 64) {
        return invalid_argument("lattice fit: max_control_points must be at least 64 (4x4x4)");
    }
    double cell = options.cell_size * diagonal;
    lattice::LatticeDims dims;
    for (;;) {
        const glm::dvec3 extent = region.extent();
        const auto points_on = [&](int axis) {
            return static_cast<std::uint32_t>(std::max(1.0, std::ceil(extent[axis] / cell))) + 3;
        };
        dims = {points_on(0), points_on(1), points_on(2)};
        if (dims.point_count() <= options.max_control_points) break;
        cell *= 1.05;
    }
    return make_box_lattice(region, dims);
}

namespace {

// Which (mesh, skin) pairs are drawn, in mesh instance order, and which primitives of them.
struct BoundMesh {
    std::uint32_t mesh;
    std::uint32_t skin;
};

Vector<BoundMesh> skinned_meshes(const anim::Model& model) {
    Vector<BoundMesh> result;
    for (const anim::MeshInstance& instance : model.mesh_instances) {
        if (instance.skin < 0) continue;
        const BoundMesh bound{instance.mesh, std::uint32_t(instance.skin)};
        const bool seen = std::any_of(result.begin(), result.end(), [&](const BoundMesh& b) {
            return b.mesh == bound.mesh && b.skin == bound.skin;
        });
        if (!seen) result.push_back(bound);
    }
    return result;
}

bool has_morph_delta(const anim::Primitive& primitive, std::uint32_t v) {
    for (const anim::MorphTarget& target : primitive.morph_targets) {
        if (!target.positions.empty() && target.positions[v] != glm::vec3(0.0f)) return true;
        if (!target.normals.empty() && target.normals[v] != glm::vec3(0.0f)) return true;
    }
    return false;
}

// Skinning matrices of every skeleton lattice's joints at one pose.
using SampledPose = Vector<Vector<glm::mat4>>;

// Skinning matrices of every skeleton lattice's joints at every sampled pose: the rest pose,
// then samples_per_clip evenly spaced times of each clip (clamped at both ends).
Vector<SampledPose> sample_poses(const std::shared_ptr<const anim::Model>& model,
                                 std::span<const SkeletonLattice> skeleton_lattices,
                                 std::uint32_t samples_per_clip) {
    anim::ModelInstance probe(model, 1);
    Vector<SampledPose> poses;  // [pose][skeleton lattice][joint]
    const auto record = [&] {
        probe.evaluate();
        SampledPose& pose = poses.emplace_back();
        for (const SkeletonLattice& skeleton_lattice : skeleton_lattices) {
            skeleton_lattice.gather_skinning_matrices(
                probe, pose.emplace_back(skeleton_lattice.joints.size()));
        }
    };
    probe.animator().stop();
    record();
    for (std::uint32_t clip = 0; clip < model->clips.size(); ++clip) {
        (void)probe.animator().play(clip, anim::WrapMode::clamp);
        const float duration = model->clips[clip].duration;
        for (std::uint32_t n = 0; n < samples_per_clip; ++n) {
            const float t =
                samples_per_clip > 1 ? duration * float(n) / float(samples_per_clip - 1) : 0.0f;
            probe.animator().set_time(t);
            record();
        }
    }
    return poses;
}

// What the refinement of `mesh` needs over `poses` at the options' finest settings, each pose
// updated until its decisions settle (the deepest cascade of splits settles within
// converge_frames_bound() updates), with the options' largest triangle budget.
Result<RefinementPeaks> record_refinement_peaks(const refine::RefineMesh& mesh,
                                                const SkeletonLattice& skeleton_lattice,
                                                std::uint32_t lattice_index,
                                                const Vector<SampledPose>& poses,
                                                const CharacterOptions& options) {
    refine::RefineOptions recording = options.refine;
    recording.triangle_budget = refine_triangle_budget(options, mesh.triangle_count());
    recording.split_budget = recording.touched_budget = recording.vertex_budget = 0;
    recording.evaluation_budget = 0;
    recording.sweep_period = 1;
    Result<refine::RefineInstance> refiner = refine::RefineInstance::create(mesh, recording);
    if (!refiner) return refiner.status();
    Vector<glm::vec3> control_points(skeleton_lattice.lattice.dims().point_count());
    RefinementPeaks peaks;
    for (const SampledPose& pose : poses) {
        const control::ControlPointSkinningJob skinning{&skeleton_lattice.weights,
                                                        pose[lattice_index], control_points};
        if (!skinning.run()) return skinning.validate();
        for (std::uint32_t update = 0; update < refiner->converge_frames_bound(); ++update) {
            LATTICESKIN_RETURN_IF_ERROR(refiner->update(control_points));
            const refine::RefineStats& stats = refiner->stats();
            peaks.triangles = std::max(peaks.triangles, stats.triangles);
            peaks.splits = std::max(peaks.splits, stats.live_splits);
            peaks.touched_roots = std::max(peaks.touched_roots, stats.touched_roots);
            peaks.vertices = std::max(peaks.vertices, stats.added_vertices);
            if (stats.splits == 0 && stats.merges == 0) break;
        }
    }
    return peaks;
}

// Which skins share a lattice: the skins with drawn vertices (`skinning`), grouped where their
// joint sets intersect (transitively), each group's skins ascending, the groups by their first
// skin. A skin joins a group only when every joint they share has the same inverse bind matrix
// in both (lattice_joints): otherwise their bind spaces differ (one bind-pose position is
// two places), no lattice embeds both meshes, and the skin keeps a lattice of its own.
Vector<Vector<std::uint32_t>> skin_groups(const anim::Model& model, const Vector<bool>& skinning) {
    const auto shares_joint = [&](const Vector<std::uint32_t>& a, const Vector<std::uint32_t>& b) {
        Vector<bool> in_a(model.skeleton.joint_count(), false);
        for (const std::uint32_t s : a)
            for (const std::uint32_t joint : model.skins[s].joints)
                in_a[joint] = true;
        for (const std::uint32_t s : b)
            for (const std::uint32_t joint : model.skins[s].joints)
                if (in_a[joint]) return true;
        return false;
    };
    const auto merged = [](const Vector<std::uint32_t>& a, const Vector<std::uint32_t>& b) {
        Vector<std::uint32_t> skins;
        std::merge(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(skins));
        return skins;
    };
    const auto one_bind_space = [&](const Vector<std::uint32_t>& skins) {
        Vector<character::LatticeJoint> joints;
        Vector<Vector<std::uint32_t>> joint_maps;
        return CharacterAssetAccess::lattice_joints(model, skins, joints, joint_maps).ok();
    };
    Vector<Vector<std::uint32_t>> groups;
    for (std::uint32_t s = 0; s < model.skins.size(); ++s) {
        if (!skinning[s]) continue;
        std::int64_t joined = -1;  // the group s is in
        const Vector<std::uint32_t> alone{s};
        for (std::size_t g = 0; g < groups.size(); ++g) {
            if (std::int64_t(g) == joined) continue;
            const Vector<std::uint32_t>& with = joined < 0 ? alone : groups[std::size_t(joined)];
            if (!shares_joint(groups[g], with)) continue;
            Vector<std::uint32_t> skins = merged(groups[g], with);
            if (!one_bind_space(skins)) continue;
            if (joined < 0) {
                groups[g] = std::move(skins);
                joined = std::int64_t(g);
            } else {  // s joins two groups: the later one goes into the earlier one
                groups[std::size_t(joined)] = std::move(skins);
                groups.erase(groups.begin() + std::ptrdiff_t(g));
                --g;
            }
        }
        if (joined < 0) groups.push_back(alone);
    }
    return groups;
}

// The set-up behind build_character and build_character_with_lattice (shared_lattice null: fit
// a box per skeleton lattice).
Result<CharacterAsset> build(std::shared_ptr<const anim::Model> model,
                             const lattice::Lattice* shared_lattice,
                             const CharacterOptions& options, const LogSink& log) {
    if (!model) return invalid_argument("character: no model");
    LATTICESKIN_RETURN_IF_ERROR(model->validate());
    LATTICESKIN_RETURN_IF_ERROR(character::validate(options));

    CharacterAsset asset = CharacterAssetAccess::blank(model, options, shared_lattice != nullptr);
    Vector<SkeletonLattice>& skeleton_lattices = CharacterAssetAccess::skeleton_lattices(asset);
    const Vector<BoundMesh> bound = skinned_meshes(*model);

    // One lattice per group of skins over one skeleton (skin_groups), around the bind-space
    // positions of every drawn primitive they skin.
    Vector<lattice::Aabb> skin_bounds(model->skins.size());
    for (const BoundMesh& b : bound) {
        for (const anim::Primitive& primitive : model->meshes[b.mesh].primitives) {
            if (!primitive.drawn()) continue;
            for (const glm::vec3& p : primitive.positions)
                skin_bounds[b.skin].extend(glm::dvec3(p));
        }
    }
    Vector<bool> skinning(model->skins.size());
    for (std::uint32_t s = 0; s < model->skins.size(); ++s)
        skinning[s] = !skin_bounds[s].empty();
    Vector<std::int32_t> lattice_of_skin(model->skins.size(), -1);
    for (Vector<std::uint32_t>& skins : skin_groups(*model, skinning)) {
        lattice::Aabb bounds;
        for (const std::uint32_t s : skins) {
            bounds.extend(skin_bounds[s].min);
            bounds.extend(skin_bounds[s].max);
            lattice_of_skin[s] = static_cast<std::int32_t>(skeleton_lattices.size());
        }
        Result<lattice::Lattice> lattice = shared_lattice
                                               ? Result<lattice::Lattice>(*shared_lattice)
                                               : fit_box_lattice(bounds, options.lattice);
        if (!lattice) {
            Status status = lattice.status();
            return status.with_context(format("skins[%u]: ", skins.front()));
        }
        SkeletonLattice& skeleton_lattice =
            skeleton_lattices.emplace_back(SkeletonLattice{std::move(skins),
                                                           {},
                                                           {},
                                                           std::move(lattice).value(),
                                                           {},
                                                           glm::length(bounds.extent())});
        // skin_groups made one bind space of them.
        LATTICESKIN_RETURN_IF_ERROR(CharacterAssetAccess::lattice_joints(
            *model, skeleton_lattice.skins, skeleton_lattice.joints, skeleton_lattice.joint_maps));
    }

    // Embed every vertex; gather each skin's vertices and influences for the fit.
    struct FitInput {
        Vector<glm::dvec3> positions;
        Vector<lattice::Embedding> embeddings;
        Vector<std::uint16_t> joints;
        Vector<float> weights;
        std::uint32_t per_vertex = 0;
    };
    Vector<FitInput> fit_inputs(skeleton_lattices.size());
    // A LatticePrimitive before its classification (which needs the fitted coefficients).
    struct Pending {
        std::uint32_t mesh, primitive, skin, skeleton_lattice;
        Vector<lattice::Embedding> embeddings;
        Vector<std::uint16_t> joints;  // the influences', indexing the lattice's joints
    };
    Vector<Pending> pending;
    // A skin's primitives may differ in influences per vertex: the fit takes the widest.
    for (const BoundMesh& b : bound) {
        if (lattice_of_skin[b.skin] < 0) continue;
        std::uint32_t& per_vertex = fit_inputs[std::size_t(lattice_of_skin[b.skin])].per_vertex;
        for (const anim::Primitive& p : model->meshes[b.mesh].primitives) {
            per_vertex = std::max(per_vertex, p.influences.per_vertex);
        }
    }
    for (const BoundMesh& b : bound) {
        if (lattice_of_skin[b.skin] < 0) continue;
        const auto sl = static_cast<std::uint32_t>(lattice_of_skin[b.skin]);
        const lattice::Lattice& lattice = skeleton_lattices[sl].lattice;
        const anim::Mesh& mesh = model->meshes[b.mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            const anim::Primitive& primitive = mesh.primitives[p];
            if (!primitive.drawn()) continue;
            if (primitive.influences.empty()) {
                return invalid_data(
                    format("meshes[%u].primitives[%u]: skinned by skins[%u] but "
                           "has no joint influences",
                           b.mesh, p, b.skin));
            }
            Pending& lp = pending.emplace_back(Pending{b.mesh, p, b.skin, sl, {}, {}});
            const std::span<const std::uint32_t> joint_map =
                skeleton_lattices[sl].joint_map(b.skin);
            for (const std::uint16_t joint : primitive.influences.joints)
                lp.joints.push_back(static_cast<std::uint16_t>(joint_map[joint]));
            lp.embeddings.resize(primitive.vertex_count());
            Result<lattice::EmbedStats> stats =
                lattice::embed_points(lattice, primitive.positions, lp.embeddings);
            if (!stats) {
                Status status = stats.status();
                return status.with_context(format("meshes[%u].primitives[%u]: ", b.mesh, p));
            }
            if (stats->outside > 0) {
                log.warn(
                    format("meshes[%u].primitives[%u]: %zu of %zu vertices lie outside the "
                           "lattice and follow their bones directly",
                           b.mesh, p, stats->outside, stats->points));
            }
            FitInput& input = fit_inputs[sl];
            const std::uint32_t per_vertex = primitive.influences.per_vertex;
            for (std::uint32_t v = 0; v < primitive.vertex_count(); ++v) {
                if (!lp.embeddings[v].inside() || has_morph_delta(primitive, v)) continue;
                input.positions.push_back(glm::dvec3(primitive.positions[v]));
                input.embeddings.push_back(lp.embeddings[v]);
                for (std::uint32_t k = 0; k < input.per_vertex; ++k) {
                    const bool real = k < per_vertex;
                    input.joints.push_back(real ? lp.joints[v * per_vertex + k] : 0);
                    input.weights.push_back(real ? primitive.influences.weights[v * per_vertex + k]
                                                 : 0.0f);
                }
            }
        }
    }

    for (std::uint32_t sl = 0; sl < skeleton_lattices.size(); ++sl) {
        SkeletonLattice& skeleton_lattice = skeleton_lattices[sl];
        const FitInput& input = fit_inputs[sl];
        const auto joint_count = static_cast<std::uint32_t>(skeleton_lattice.joints.size());
        Result<control::SkeletalLatticeWeights> weights = fit_skeletal_lattice(
            skeleton_lattice.lattice, input.positions, input.embeddings,
            {input.per_vertex, input.joints, input.weights}, joint_count, options.skeletal);
        if (!weights) {
            Status status = weights.status();
            return status.with_context(format("skins[%u]: ", skeleton_lattice.skins.front()));
        }
        skeleton_lattice.weights = std::move(weights).value();
    }

    // Classify every vertex by the error the fit leaves over the sampled poses.
    const auto poses = sample_poses(model, skeleton_lattices, options.samples_per_clip);
    Vector<StoredPrimitive> stored;
    for (Pending& lp : pending) {
        const anim::Primitive& primitive = model->meshes[lp.mesh].primitives[lp.primitive];
        const SkeletonLattice& skeleton_lattice = skeleton_lattices[lp.skeleton_lattice];
        const std::uint32_t n = primitive.vertex_count();
        Result<lattice::CellGroupedEmbeddings> all = lattice::CellGroupedEmbeddings::create(
            skeleton_lattice.lattice.dims(), lp.embeddings, primitive.positions);
        if (!all) return all.status();
        Vector<double> error(n, 0.0);
        Vector<glm::vec3> control_points(skeleton_lattice.lattice.dims().point_count());
        Vector<glm::vec3> by_lattice(n), by_bones(n);
        for (const auto& pose : poses) {
            const Vector<glm::mat4>& matrices = pose[lp.skeleton_lattice];
            const control::ControlPointSkinningJob control_skinning{&skeleton_lattice.weights,
                                                                    matrices, control_points};
            if (!control_skinning.run()) return control_skinning.validate();
            const lattice::FfdDeformJob deform{&*all, control_points, by_lattice};
            if (!deform.run()) return deform.validate();
            anim::SkinningJob skinning;
            skinning.skinning_matrices = matrices;
            skinning.influences_per_vertex = primitive.influences.per_vertex;
            skinning.joints = lp.joints;
            skinning.weights = primitive.influences.weights;
            skinning.positions = primitive.positions;
            skinning.out_positions = by_bones;
            skinning.run();
            for (std::uint32_t v = 0; v < n; ++v) {
                error[v] = std::max(error[v], double(glm::length(by_lattice[v] - by_bones[v])));
            }
        }
        StoredPrimitive& out = stored.emplace_back();
        out.mesh = lp.mesh;
        out.primitive = lp.primitive;
        out.skin = lp.skin;
        out.skeleton_lattice = lp.skeleton_lattice;
        // (error - half) / half, written so that a threshold too large for a double (half
        // infinite) puts every vertex on the lattice instead of giving NaN weights.
        const double half = 0.5 * options.direct_threshold * skeleton_lattice.diagonal;
        out.direct_weight.resize(n);
        for (std::uint32_t v = 0; v < n; ++v) {
            const bool forced = !lp.embeddings[v].inside() || has_morph_delta(primitive, v);
            out.direct_weight[v] =
                forced ? 1.0f : float(std::clamp(error[v] / half - 1.0, 0.0, 1.0));
        }
        out.embeddings = std::move(lp.embeddings);
        out.normals = CharacterAssetAccess::lattice_normals(primitive);
        Vector<std::uint8_t> refinable;
        Result<refine::RefineMesh> refine_mesh = build_refine_mesh(
            skeleton_lattice.lattice, CharacterAssetAccess::refine_input(primitive, out, refinable),
            format("meshes[%u].primitives[%u]", out.mesh, out.primitive));
        if (!refine_mesh) return refine_mesh.status();
        out.refine_mesh = std::move(refine_mesh).value();
        if (options.refinement) {
            Result<RefinementPeaks> peaks = record_refinement_peaks(
                *out.refine_mesh, skeleton_lattice, lp.skeleton_lattice, poses, options);
            if (!peaks) {
                return Status(peaks.status())
                    .with_context(format("meshes[%u].primitives[%u]: recording the refinement: ",
                                         out.mesh, out.primitive));
            }
            out.refine_peaks = *peaks;
        }
    }
    LATTICESKIN_RETURN_IF_ERROR(CharacterAssetAccess::finish(asset, std::move(stored)));
    return asset;
}

}  // namespace

Result<CharacterAsset> build_character(std::shared_ptr<const anim::Model> model,
                                       const CharacterOptions& options, const LogSink& log) {
    return build(std::move(model), nullptr, options, log);
}

Result<CharacterAsset> build_character_with_lattice(std::shared_ptr<const anim::Model> model,
                                                    const lattice::Lattice& lattice,
                                                    const CharacterOptions& options,
                                                    const LogSink& log) {
    return build(std::move(model), &lattice, options, log);
}

}  // namespace latticeskin::offline
