// Offline set-up of a CharacterAsset: lattice fit, embedding, coefficients, vertex classes.
#include <algorithm>
#include <cmath>
#include <utility>

#include "character_internal.h"
#include "latticeskin/anim/skinning.h"
#include "latticeskin/character/character.h"
#include "latticeskin/lattice/embed.h"
#include "latticeskin/lattice/generators.h"

namespace latticeskin::character {

namespace {

bool positive(double x) {
    return x > 0.0 && std::isfinite(x);
}

Status validate_fit(const LatticeFitOptions& options) {
    if (!positive(options.cell_size) || !(options.margin >= 0.0 && std::isfinite(options.margin))) {
        return invalid_argument("lattice fit: margin must be >= 0 and cell_size > 0, both finite");
    }
    return {};
}

}  // namespace

Status validate(const CharacterOptions& options) {
    LATTICESKIN_RETURN_IF_ERROR(validate_fit(options.lattice));
    if (!positive(options.direct_threshold)) {
        return invalid_argument("character: direct_threshold must be positive and finite");
    }
    if (!positive(options.skeletal.smoothness) || !positive(options.skeletal.rigid_prior)) {
        return invalid_argument(
            "character: smoothness and rigid_prior must be positive and finite");
    }
    if (options.skeletal.bones_per_point == 0) {
        return invalid_argument("character: bones_per_point must be at least 1");
    }
    if (options.samples_per_clip > 4096) {
        return invalid_argument(
            format("character: samples_per_clip %u exceeds 4096", options.samples_per_clip));
    }
    LATTICESKIN_RETURN_IF_ERROR(validate(options.refine));
    if (!(options.refine_budget_factor >= 1.0) || options.refine_budget_factor > 64.0) {
        return invalid_argument("character: refine_budget_factor must lie in [1, 64]");
    }
    return {};
}

std::uint32_t refine_triangle_budget(const CharacterOptions& options, std::uint32_t triangles) {
    const double budget = options.refine.triangle_budget != 0
                              ? double(options.refine.triangle_budget)
                              : options.refine_budget_factor * double(triangles);
    return static_cast<std::uint32_t>(std::clamp(
        budget, double(triangles), double(std::max(triangles, refine::max_refine_budget))));
}

Result<lattice::Lattice> fit_box_lattice(const lattice::Aabb& bounds,
                                         const LatticeFitOptions& options) {
    if (bounds.empty()) return invalid_argument("lattice fit: no vertices to fit around");
    const double diagonal = glm::length(bounds.extent());
    if (!(diagonal > 0.0) || !std::isfinite(diagonal)) {
        return invalid_argument("lattice fit: the vertices' bounds have no extent");
    }
    LATTICESKIN_RETURN_IF_ERROR(validate_fit(options));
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
    if (options.resolution) return lattice::make_box_lattice(region, *options.resolution);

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
    return lattice::make_box_lattice(region, dims);
}

namespace {

// Which (mesh, skin) pairs are drawn, in mesh instance order, and which primitives of them.
struct BoundMesh {
    std::uint32_t mesh;
    std::uint32_t skin;
};

std::vector<BoundMesh> skinned_meshes(const anim::Model& model) {
    std::vector<BoundMesh> result;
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

// The primitive's vertices selected by `vertices`, with everything skinning them needs.
anim::Primitive select_vertices(const anim::Primitive& source, std::span<const glm::vec3> normals,
                                std::span<const std::uint32_t> vertices) {
    anim::Primitive part;
    part.topology = anim::Topology::points;
    const std::uint32_t per_vertex = source.influences.per_vertex;
    part.influences.per_vertex = per_vertex;
    part.morph_targets.resize(source.morph_targets.size());
    for (const std::uint32_t v : vertices) {
        part.positions.push_back(source.positions[v]);
        part.normals.push_back(normals[v]);
        for (std::uint32_t k = 0; k < per_vertex; ++k) {
            part.influences.joints.push_back(source.influences.joints[v * per_vertex + k]);
            part.influences.weights.push_back(source.influences.weights[v * per_vertex + k]);
        }
        for (std::size_t t = 0; t < source.morph_targets.size(); ++t) {
            const anim::MorphTarget& from = source.morph_targets[t];
            anim::MorphTarget& to = part.morph_targets[t];
            if (!from.positions.empty()) to.positions.push_back(from.positions[v]);
            if (!from.normals.empty()) to.normals.push_back(from.normals[v]);
        }
        part.indices.push_back(static_cast<std::uint32_t>(part.indices.size()));
    }
    return part;
}

// Skinning matrices of every skin at every sampled pose: the rest pose, then
// samples_per_clip evenly spaced times of each clip (clamped at both ends).
std::vector<std::vector<std::vector<glm::mat4>>> sample_poses(
    const std::shared_ptr<const anim::Model>& model, std::uint32_t samples_per_clip) {
    anim::ModelInstance probe(model, 1);
    std::vector<std::vector<std::vector<glm::mat4>>> poses;  // [pose][skin][joint]
    const auto record = [&] {
        probe.evaluate();
        std::vector<std::vector<glm::mat4>>& pose = poses.emplace_back();
        for (std::uint32_t s = 0; s < model->skins.size(); ++s) {
            const std::span<const glm::mat4> m = probe.skinning_matrices(s);
            pose.emplace_back(m.begin(), m.end());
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

// Bounds of skinned or moved vertices are kept per group of consecutive vertices, at most this
// many groups per primitive: smaller groups make tighter boxes (a rotated box, or morph
// displacements summed per target, grow with the group) for more work per frame.
constexpr std::size_t kBoundsGroups = 64;

std::size_t bounds_group_size(std::size_t vertices) {
    return std::max<std::size_t>(1, (vertices + kBoundsGroups - 1) / kBoundsGroups);
}

// Extends `bounds` by vertex v of `primitive` (its rest position and morph displacements).
void extend_morphable(MorphableBounds& bounds, const anim::Primitive& primitive, std::uint32_t v) {
    bounds.rest.extend(glm::dvec3(primitive.positions[v]));
    bounds.displacements.resize(primitive.morph_targets.size());
    for (std::size_t t = 0; t < primitive.morph_targets.size(); ++t) {
        const anim::MorphTarget& target = primitive.morph_targets[t];
        if (!target.positions.empty())
            bounds.displacements[t].extend(glm::dvec3(target.positions[v]));
    }
}

// Area-weighted face normals at the vertices: the normals of a primitive that has none.
std::vector<glm::vec3> face_normals(const anim::Primitive& primitive) {
    std::vector<glm::vec3> normals(primitive.vertex_count(), glm::vec3(0.0f));
    for (std::size_t t = 0; t + 2 < primitive.indices.size(); t += 3) {
        const std::uint32_t a = primitive.indices[t], b = primitive.indices[t + 1],
                            c = primitive.indices[t + 2];
        const glm::vec3 n = glm::cross(primitive.positions[b] - primitive.positions[a],
                                       primitive.positions[c] - primitive.positions[a]);
        normals[a] += n;
        normals[b] += n;
        normals[c] += n;
    }
    for (glm::vec3& n : normals) {
        const float length = glm::length(n);
        if (length > 0.0f) n /= length;
    }
    return normals;
}

// The Bezier control points of the uniform cubic B-spline segment restricted to [a, b]: row k
// (Bezier point k) weights the 4 control points by each basis function's blossom at k copies of
// b and 3 - k of a (the polar form of 6 B_i(s) = p_i0 + p_i1 s + p_i2 s^2 + p_i3 s^3).
glm::mat4 restricted_bezier(double a, double b) {
    static constexpr double p[4][4] = {{1, -3, 3, -1}, {4, 0, -6, 3}, {1, 3, 3, -3}, {0, 0, 0, 1}};
    glm::mat4 m(0.0f);
    for (int k = 0; k < 4; ++k) {
        const double x[3] = {k > 2 ? b : a, k > 1 ? b : a, k > 0 ? b : a};
        const double e1 = (x[0] + x[1] + x[2]) / 3.0;
        const double e2 = (x[0] * x[1] + x[0] * x[2] + x[1] * x[2]) / 3.0;
        const double e3 = x[0] * x[1] * x[2];
        for (int i = 0; i < 4; ++i)
            m[i][k] = float((p[i][0] + p[i][1] * e1 + p[i][2] * e2 + p[i][3] * e3) / 6.0);
    }
    return m;
}

// Extends `box` by the part of triangle `corners` (global lattice parameters) inside the unit
// cube at `cell` (its local parameters): the triangle clipped against the cube's six faces.
void extend_by_clipped(lattice::AabbF& box, const glm::dvec3 (&corners)[3],
                       const glm::dvec3& cell) {
    glm::dvec3 polygon[9], clipped[9];  // a triangle clipped by 6 planes has at most 9 corners
    int count = 3;
    for (int c = 0; c < 3; ++c)
        polygon[c] = corners[c] - cell;
    for (int plane = 0; plane < 6 && count > 0; ++plane) {
        const int axis = plane / 2;
        // Inside: x[axis] >= 0 (even planes) or x[axis] <= 1 (odd planes).
        const auto distance = [&](const glm::dvec3& p) {
            return plane % 2 == 0 ? p[axis] : 1.0 - p[axis];
        };
        int out = 0;
        for (int i = 0; i < count; ++i) {
            const glm::dvec3& a = polygon[i];
            const glm::dvec3& b = polygon[(i + 1) % count];
            const double da = distance(a), db = distance(b);
            if (da >= 0.0) clipped[out++] = a;
            if ((da >= 0.0) != (db >= 0.0)) clipped[out++] = a + (b - a) * (da / (da - db));
        }
        count = out;
        std::copy(clipped, clipped + count, polygon);
    }
    for (int i = 0; i < count; ++i)
        box.extend(glm::vec3(glm::clamp(polygon[i], 0.0, 1.0)));
}

// The patches of a lattice primitive: per cell, the box of the parameters (s,t,u) its points
// take. Vertices with a direct weight below 1 contribute their embedding. With refinement, a
// refinable triangle gains points anywhere in its rest-space triangle: in an affine rest lattice
// their parameters are means of the corners' (global parameters), so within the corners'
// parameter triangle, which adds its part to every cell it crosses; otherwise every cell whose
// image's box (Lattice::cell_bounds) meets the triangle's rest-space box gains its whole cube
// (the LTT's candidates of the cubes under that box are the cells to try).
std::vector<CellPatch> bound_patches(const lattice::Lattice& lattice,
                                     const anim::Primitive& primitive,
                                     std::span<const lattice::Embedding> embeddings,
                                     std::span<const float> direct_weight,
                                     std::span<const std::uint8_t> refinable, bool refined,
                                     bool rest_affine) {
    const lattice::LatticeDims& dims = lattice.dims();
    std::vector<lattice::AabbF> boxes(dims.cell_count());
    for (std::size_t v = 0; v < embeddings.size(); ++v) {
        if (direct_weight[v] < 1.0f && embeddings[v].inside())
            boxes[embeddings[v].cell].extend(embeddings[v].stu);
    }
    const glm::uvec3 cells = dims.cells();
    const lattice::Ltt& ltt = lattice.ltt();
    for (std::size_t t = 0; refined && t < refinable.size(); ++t) {
        if (refinable[t] == 0) continue;
        lattice::Aabb box;
        glm::dvec3 corners[3];
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t v = primitive.indices[3 * t + c];
            corners[c] = rest_affine ? glm::dvec3(dims.cell_coords(embeddings[v].cell)) +
                                           glm::dvec3(embeddings[v].stu)
                                     : glm::dvec3(primitive.positions[v]);
            box.extend(corners[c]);
        }
        if (rest_affine) {
            const glm::uvec3 first = glm::min(glm::uvec3(glm::floor(box.min)), cells - 1u);
            const glm::uvec3 last = glm::min(glm::uvec3(glm::floor(box.max)), cells - 1u);
            for (std::uint32_t k = first.z; k <= last.z; ++k)
                for (std::uint32_t j = first.y; j <= last.y; ++j)
                    for (std::uint32_t i = first.x; i <= last.x; ++i)
                        extend_by_clipped(boxes[dims.cell_index({i, j, k})], corners,
                                          glm::dvec3(i, j, k));
            continue;
        }
        glm::uvec3 first, last;
        for (int a = 0; a < 3; ++a) {
            const double lo = (box.min[a] - ltt.origin()[a]) / ltt.cube_edge();
            const double hi = (box.max[a] - ltt.origin()[a]) / ltt.cube_edge();
            const double top = double(ltt.dims()[a] - 1);
            first[a] = static_cast<std::uint32_t>(std::clamp(std::floor(lo), 0.0, top));
            last[a] = static_cast<std::uint32_t>(std::clamp(std::floor(hi), 0.0, top));
        }
        for (std::uint32_t k = first.z; k <= last.z; ++k)
            for (std::uint32_t j = first.y; j <= last.y; ++j)
                for (std::uint32_t i = first.x; i <= last.x; ++i) {
                    const std::uint32_t cube = i + ltt.dims().x * (j + ltt.dims().y * k);
                    for (const std::uint32_t cell : ltt.candidates(cube)) {
                        const lattice::Aabb& image = lattice.cell_bounds(cell);
                        if (glm::any(glm::lessThan(image.max, box.min)) ||
                            glm::any(glm::greaterThan(image.min, box.max))) {
                            continue;
                        }
                        boxes[cell].extend(glm::vec3(0.0f));
                        boxes[cell].extend(glm::vec3(1.0f));
                    }
                }
    }
    std::vector<CellPatch> patches;
    for (std::uint32_t cell = 0; cell < boxes.size(); ++cell) {
        const lattice::AabbF& box = boxes[cell];
        if (box.empty()) continue;
        CellPatch& patch = patches.emplace_back();
        patch.cell = cell;
        for (int a = 0; a < 3; ++a)
            patch.bezier[a] = restricted_bezier(box.min[a], box.max[a]);
    }
    return patches;
}

}  // namespace

Result<CharacterAsset> CharacterAssetAccess::build(std::shared_ptr<const anim::Model> model,
                                                   const lattice::Lattice* shared_lattice,
                                                   const CharacterOptions& options,
                                                   const LogSink& log) {
    if (!model) return invalid_argument("character: no model");
    LATTICESKIN_RETURN_IF_ERROR(model->validate());
    LATTICESKIN_RETURN_IF_ERROR(validate(options));

    CharacterAsset asset = blank(model, options, shared_lattice != nullptr);
    const std::vector<BoundMesh> bound = skinned_meshes(*model);

    // One lattice per skin, around the bind-space positions of every drawn primitive it skins.
    std::vector<std::int32_t> lattice_of_skin(model->skins.size(), -1);
    for (std::uint32_t s = 0; s < model->skins.size(); ++s) {
        lattice::Aabb bounds;
        for (const BoundMesh& b : bound) {
            if (b.skin != s) continue;
            for (const anim::Primitive& primitive : model->meshes[b.mesh].primitives) {
                if (!primitive.drawn()) continue;
                for (const glm::vec3& p : primitive.positions)
                    bounds.extend(glm::dvec3(p));
            }
        }
        if (bounds.empty()) continue;
        Result<lattice::Lattice> lattice = shared_lattice
                                               ? Result<lattice::Lattice>(*shared_lattice)
                                               : fit_box_lattice(bounds, options.lattice);
        if (!lattice) {
            Status status = lattice.status();
            return status.with_context(format("skins[%u]: ", s));
        }
        lattice_of_skin[s] = static_cast<std::int32_t>(asset.skin_lattices_.size());
        asset.skin_lattices_.push_back(
            SkinLattice{s, std::move(lattice).value(), {}, glm::length(bounds.extent())});
    }

    // Embed every vertex; gather each skin's vertices and influences for the fit.
    struct FitInput {
        std::vector<glm::dvec3> positions;
        std::vector<lattice::Embedding> embeddings;
        std::vector<std::uint16_t> joints;
        std::vector<float> weights;
        std::uint32_t per_vertex = 0;
    };
    std::vector<FitInput> fit_inputs(asset.skin_lattices_.size());
    // A LatticePrimitive before its classification (which needs the fitted coefficients).
    struct Pending {
        std::uint32_t mesh, primitive, skin_lattice;
        std::vector<lattice::Embedding> embeddings;
    };
    std::vector<Pending> pending;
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
        const lattice::Lattice& lattice = asset.skin_lattices_[sl].lattice;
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
            Pending& lp = pending.emplace_back(Pending{b.mesh, p, sl, {}});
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
                    input.joints.push_back(real ? primitive.influences.joints[v * per_vertex + k]
                                                : 0);
                    input.weights.push_back(real ? primitive.influences.weights[v * per_vertex + k]
                                                 : 0.0f);
                }
            }
        }
    }

    for (std::uint32_t sl = 0; sl < asset.skin_lattices_.size(); ++sl) {
        SkinLattice& skin_lattice = asset.skin_lattices_[sl];
        const FitInput& input = fit_inputs[sl];
        const std::uint32_t joint_count = model->skins[skin_lattice.skin].joint_count();
        Result<control::SkeletalLatticeWeights> weights = control::fit_skeletal_lattice(
            skin_lattice.lattice, input.positions, input.embeddings,
            {input.per_vertex, input.joints, input.weights}, joint_count, options.skeletal);
        if (!weights) {
            Status status = weights.status();
            return status.with_context(format("skins[%u]: ", skin_lattice.skin));
        }
        skin_lattice.weights = std::move(weights).value();
    }

    // Classify every vertex by the error the fit leaves over the sampled poses.
    const auto poses = sample_poses(model, options.samples_per_clip);
    std::vector<StoredPrimitive> stored;
    for (Pending& lp : pending) {
        const anim::Primitive& primitive = model->meshes[lp.mesh].primitives[lp.primitive];
        const SkinLattice& skin_lattice = asset.skin_lattices_[lp.skin_lattice];
        const std::uint32_t n = primitive.vertex_count();
        Result<lattice::CellGroupedEmbeddings> all = lattice::CellGroupedEmbeddings::create(
            skin_lattice.lattice.dims(), lp.embeddings, primitive.positions);
        if (!all) return all.status();
        std::vector<double> error(n, 0.0);
        std::vector<glm::vec3> control_points(skin_lattice.lattice.dims().point_count());
        std::vector<glm::vec3> by_lattice(n), by_bones(n);
        for (const auto& pose : poses) {
            const std::vector<glm::mat4>& matrices = pose[skin_lattice.skin];
            control::skin_control_points(skin_lattice.weights, matrices, control_points);
            LATTICESKIN_RETURN_IF_ERROR(lattice::deform_points(*all, control_points, by_lattice));
            anim::SkinningJob skinning;
            skinning.skinning_matrices = matrices;
            skinning.influences_per_vertex = primitive.influences.per_vertex;
            skinning.joints = primitive.influences.joints;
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
        out.skin_lattice = lp.skin_lattice;
        const double full = options.direct_threshold * skin_lattice.diagonal;
        out.direct_weight.resize(n);
        for (std::uint32_t v = 0; v < n; ++v) {
            const bool forced = !lp.embeddings[v].inside() || has_morph_delta(primitive, v);
            out.direct_weight[v] =
                forced ? 1.0f : float(std::clamp((error[v] - 0.5 * full) / (0.5 * full), 0.0, 1.0));
        }
        out.embeddings = std::move(lp.embeddings);
    }
    LATTICESKIN_RETURN_IF_ERROR(finish(asset, std::move(stored)));
    return asset;
}

Status CharacterAssetAccess::finish(CharacterAsset& asset, std::vector<StoredPrimitive> stored) {
    const anim::Model& model = *asset.model_;
    for (StoredPrimitive& sp : stored) {
        const anim::Primitive& primitive = model.meshes[sp.mesh].primitives[sp.primitive];
        SkinLattice& skin_lattice = asset.skin_lattices_[sp.skin_lattice];
        const std::uint32_t n = primitive.vertex_count();
        std::vector<std::uint32_t> direct_vertices;
        std::uint32_t lattice_vertex_count = 0;
        std::vector<lattice::Embedding> lattice_embeddings = sp.embeddings;
        for (std::uint32_t v = 0; v < n; ++v) {
            const float weight = sp.direct_weight[v];
            if (weight > 0.0f) direct_vertices.push_back(v);
            if (weight == 0.0f) ++lattice_vertex_count;
            if (weight == 1.0f) lattice_embeddings[v].cell = lattice::outside_cell;
        }
        Result<lattice::CellGroupedEmbeddings> grouped = lattice::CellGroupedEmbeddings::create(
            skin_lattice.lattice.dims(), lattice_embeddings, primitive.positions);
        if (!grouped) return grouped.status();
        // Per group of direct vertices (consecutive, at most kBoundsGroups groups), per joint.
        const std::uint32_t per_vertex = primitive.influences.per_vertex;
        const std::size_t group = bounds_group_size(direct_vertices.size());
        std::vector<std::int32_t> bounds_of_joint(model.skins[skin_lattice.skin].joint_count(), -1);
        std::vector<JointBounds> direct_bounds;
        for (std::size_t first = 0; first < direct_vertices.size(); first += group) {
            std::fill(bounds_of_joint.begin(), bounds_of_joint.end(), -1);
            const std::size_t end = std::min(direct_vertices.size(), first + group);
            for (std::size_t d = first; d < end; ++d) {
                const std::uint32_t v = direct_vertices[d];
                for (std::uint32_t k = 0; k < per_vertex; ++k) {
                    if (primitive.influences.weights[v * per_vertex + k] == 0.0f) continue;
                    const std::uint16_t joint = primitive.influences.joints[v * per_vertex + k];
                    if (bounds_of_joint[joint] < 0) {
                        bounds_of_joint[joint] = static_cast<std::int32_t>(direct_bounds.size());
                        direct_bounds.push_back({joint, {}});
                    }
                    extend_morphable(direct_bounds[std::size_t(bounds_of_joint[joint])].local,
                                     primitive, v);
                }
            }
        }
        std::vector<glm::vec3> normals =
            primitive.normals.empty() ? face_normals(primitive) : primitive.normals;
        anim::Primitive direct_part = select_vertices(primitive, normals, direct_vertices);
        // Triangles with a vertex off the lattice (direct weight above zero) are not refined.
        std::vector<std::uint8_t> refinable(primitive.indices.size() / 3, 1);
        for (std::size_t t = 0; t < refinable.size(); ++t) {
            for (int c = 0; c < 3; ++c) {
                if (sp.direct_weight[primitive.indices[3 * t + c]] > 0.0f) refinable[t] = 0;
            }
        }
        refine::RefineMeshInput input;
        input.positions = primitive.positions;
        input.normals = normals;
        input.uvs = primitive.uv0;
        input.embeddings = sp.embeddings;
        input.indices = primitive.indices;
        input.refinable = refinable;
        Result<refine::RefineMesh> refine_mesh =
            refine::RefineMesh::create(skin_lattice.lattice, input,
                                       format("meshes[%u].primitives[%u]", sp.mesh, sp.primitive));
        if (!refine_mesh) return refine_mesh.status();
        refine::RefineOptions refine_options = asset.options_.refine;
        refine_options.triangle_budget =
            refine_triangle_budget(asset.options_, refine_mesh->triangle_count());
        std::vector<CellPatch> patches =
            bound_patches(skin_lattice.lattice, primitive, sp.embeddings, sp.direct_weight,
                          refinable, asset.options_.refinement, refine_mesh->rest_affine());
        asset.primitives_.push_back(LatticePrimitive{
            sp.mesh, sp.primitive, sp.skin_lattice, std::move(sp.embeddings),
            std::move(sp.direct_weight), std::move(normals), std::move(direct_vertices),
            std::move(direct_part), std::move(grouped).value(), lattice_vertex_count,
            std::move(refine_mesh).value(), refine_options, std::move(patches),
            std::move(direct_bounds)});
    }

    // Drawn primitives of unskinned mesh instances stay on the reference path.
    for (std::uint32_t mi = 0; mi < model.mesh_instances.size(); ++mi) {
        const anim::MeshInstance& instance = model.mesh_instances[mi];
        if (instance.skin >= 0) continue;
        for (const anim::Primitive& primitive : model.meshes[instance.mesh].primitives) {
            if (!primitive.drawn()) continue;
            const std::size_t group = bounds_group_size(primitive.vertex_count());
            for (std::uint32_t first = 0; first < primitive.vertex_count(); first += group) {
                ReferenceBounds& bounds = asset.reference_bounds_.emplace_back();
                bounds.mesh_instance = mi;
                bounds.joint = instance.joint;
                const std::uint32_t end =
                    std::min<std::uint32_t>(primitive.vertex_count(), first + group);
                for (std::uint32_t v = first; v < end; ++v)
                    extend_morphable(bounds.local, primitive, v);
            }
        }
    }

    // Per mesh instance, its first LatticePrimitive.
    asset.first_primitive_.assign(model.mesh_instances.size(), -1);
    for (std::uint32_t i = 0; i < model.mesh_instances.size(); ++i) {
        const anim::MeshInstance& instance = model.mesh_instances[i];
        for (std::uint32_t n = 0; n < asset.primitives_.size(); ++n) {
            const LatticePrimitive& lp = asset.primitives_[n];
            if (lp.mesh == instance.mesh &&
                asset.skin_lattices_[lp.skin_lattice].skin == std::uint32_t(instance.skin)) {
                asset.first_primitive_[i] = static_cast<std::int32_t>(n);
                break;
            }
        }
    }
    return {};
}

lattice::Aabb MorphableBounds::morphed(std::span<const float> weights) const {
    lattice::Aabb box = rest;
    for (std::size_t t = 0; t < displacements.size() && t < weights.size(); ++t) {
        if (displacements[t].empty()) continue;
        const double w = weights[t];
        const glm::dvec3 a = w * displacements[t].min, b = w * displacements[t].max;
        box.min += glm::min(a, b);
        box.max += glm::max(a, b);
    }
    return box;
}

Result<CharacterAsset> CharacterAsset::build(std::shared_ptr<const anim::Model> model,
                                             const CharacterOptions& options, const LogSink& log) {
    return CharacterAssetAccess::build(std::move(model), nullptr, options, log);
}

Result<CharacterAsset> CharacterAsset::build_with_lattice(std::shared_ptr<const anim::Model> model,
                                                          const lattice::Lattice& lattice,
                                                          const CharacterOptions& options,
                                                          const LogSink& log) {
    return CharacterAssetAccess::build(std::move(model), &lattice, options, log);
}

std::int32_t CharacterAsset::lattice_primitive(std::uint32_t mesh_instance,
                                               std::uint32_t primitive) const {
    if (mesh_instance >= first_primitive_.size() || first_primitive_[mesh_instance] < 0) {
        return -1;
    }
    const auto first = static_cast<std::uint32_t>(first_primitive_[mesh_instance]);
    for (std::uint32_t n = first; n < primitives_.size(); ++n) {
        if (primitives_[n].mesh != primitives_[first].mesh ||
            primitives_[n].skin_lattice != primitives_[first].skin_lattice) {
            break;
        }
        if (primitives_[n].primitive == primitive) return static_cast<std::int32_t>(n);
    }
    return -1;
}

double CharacterAsset::lattice_vertex_fraction() const {
    std::size_t on_lattice = 0, total = 0;
    for (const LatticePrimitive& lp : primitives_) {
        on_lattice += lp.lattice_vertex_count;
        total += lp.direct_weight.size();
    }
    return total == 0 ? 0.0 : double(on_lattice) / double(total);
}

}  // namespace latticeskin::character
