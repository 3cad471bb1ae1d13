// The runtime side of CharacterAsset: the options' checks, and everything a LatticePrimitive
// derives from what the set-up computed (CharacterAssetAccess::finish).
#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "character_internal.h"
#include "latticeskin/character/character.h"
#include "latticeskin/common/memory.h"

namespace latticeskin::character {

namespace {

bool positive(double x) {
    return x > 0.0 && std::isfinite(x);
}

}  // namespace

Status validate(const LatticeFitOptions& options) {
    if (!positive(options.cell_size) || !(options.margin >= 0.0 && std::isfinite(options.margin))) {
        return invalid_argument("lattice fit: margin must be >= 0 and cell_size > 0, both finite");
    }
    return {};
}

Status validate(const CharacterOptions& options) {
    LATTICESKIN_RETURN_IF_ERROR(validate(options.lattice));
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

refine::RefineOptions refinement_budgets(const CharacterOptions& options, std::uint32_t triangles,
                                         const RefinementPeaks& peaks) {
    refine::RefineOptions refine = options.refine;
    const std::uint32_t cap = refine_triangle_budget(options, triangles);
    refine.triangle_budget = cap;
    if (options.refine.triangle_budget != 0 || peaks.triangles == 0) return refine;
    const auto with_margin = [](std::uint32_t peak, std::uint32_t slack) {
        return static_cast<std::uint32_t>(std::min<std::uint64_t>(
            refine::max_refine_budget, (std::uint64_t(peak) * 5 + 3) / 4 + slack));
    };
    const std::uint32_t growth = peaks.triangles > triangles ? peaks.triangles - triangles : 0;
    refine.triangle_budget = std::min(cap, triangles + with_margin(growth, 64));
    refine.split_budget = with_margin(peaks.splits, 16);
    refine.touched_budget = with_margin(peaks.touched_roots, 48);
    refine.vertex_budget = with_margin(peaks.vertices, 48);
    return refine;
}

namespace {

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
Vector<glm::vec3> face_normals(const anim::Primitive& primitive) {
    Vector<glm::vec3> normals(primitive.vertex_count(), glm::vec3(0.0f));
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
Vector<CellPatch> bound_patches(const lattice::Lattice& lattice, const anim::Primitive& primitive,
                                std::span<const lattice::Embedding> embeddings,
                                std::span<const float> direct_weight,
                                std::span<const std::uint8_t> refinable, bool refined,
                                bool rest_affine) {
    const lattice::LatticeDims& dims = lattice.dims();
    Vector<lattice::AabbF> boxes(dims.cell_count());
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
    Vector<CellPatch> patches;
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

bool same_bind(const glm::mat4& a, const glm::mat4& b) {
    float largest = 0.0f, difference = 0.0f;
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) {
            largest = std::max({largest, std::abs(a[c][r]), std::abs(b[c][r])});
            difference = std::max(difference, std::abs(a[c][r] - b[c][r]));
        }
    }
    return difference <= 1e-5f * largest;
}

Status CharacterAssetAccess::lattice_joints(const anim::Model& model,
                                            std::span<const std::uint32_t> skins,
                                            Vector<LatticeJoint>& joints,
                                            Vector<Vector<std::uint32_t>>& joint_maps) {
    joints.clear();
    joint_maps.clear();
    // Per skeleton joint, its entries in `joints`: one, unless a skin lists the joint twice with
    // different inverse bind matrices (each then has its own matrix).
    Vector<Vector<std::uint32_t>> listed(model.skeleton.joint_count());
    for (const std::uint32_t s : skins) {
        const anim::Skin& skin = model.skins[s];
        Vector<std::uint32_t>& map = joint_maps.emplace_back();
        for (std::uint32_t j = 0; j < skin.joint_count(); ++j) {
            const std::uint32_t joint = skin.joints[j];
            std::int64_t found = -1;
            for (const std::uint32_t e : listed[joint]) {
                const LatticeJoint& entry = joints[e];
                if (same_bind(model.skins[entry.skin].inverse_bind_matrices[entry.index],
                              skin.inverse_bind_matrices[j])) {
                    found = e;
                    break;
                }
                if (entry.skin != s) {
                    return invalid_argument(
                        format("skins[%u] and skins[%u] share joint %u with different inverse "
                               "bind matrices: their bind spaces differ, one lattice cannot "
                               "serve both",
                               entry.skin, s, joint));
                }
            }
            if (found < 0) {
                found = std::int64_t(joints.size());
                listed[joint].push_back(std::uint32_t(found));
                joints.push_back({joint, s, j});
            }
            map.push_back(std::uint32_t(found));
        }
    }
    if (joints.size() > 65536) {
        return invalid_argument(
            format("skins[%u]: its lattice's %zu joints overflow 16-bit joint indices",
                   skins.front(), joints.size()));
    }
    return {};
}

std::span<const std::uint32_t> SkeletonLattice::joint_map(std::uint32_t skin) const {
    const auto at = std::lower_bound(skins.begin(), skins.end(), skin);
    if (at == skins.end() || *at != skin) return {};
    return joint_maps[std::size_t(at - skins.begin())];
}

void SkeletonLattice::gather_skinning_matrices(const anim::ModelInstance& animation,
                                               std::span<glm::mat4> out) const {
    assert(out.size() == joints.size());
    for (std::size_t j = 0; j < joints.size(); ++j)
        out[j] = animation.skinning_matrices(joints[j].skin)[joints[j].index];
}

Vector<glm::vec3> CharacterAssetAccess::lattice_normals(const anim::Primitive& primitive) {
    return primitive.normals.empty() ? face_normals(primitive) : primitive.normals;
}

refine::RefineMeshInput CharacterAssetAccess::refine_input(const anim::Primitive& primitive,
                                                           const StoredPrimitive& stored,
                                                           Vector<std::uint8_t>& refinable) {
    // Triangles with a vertex off the lattice (direct weight above zero) are not refined.
    refinable.assign(primitive.indices.size() / 3, 1);
    for (std::size_t t = 0; t < refinable.size(); ++t) {
        for (int c = 0; c < 3; ++c) {
            if (stored.direct_weight[primitive.indices[3 * t + c]] > 0.0f) refinable[t] = 0;
        }
    }
    refine::RefineMeshInput input;
    input.positions = primitive.positions;
    input.normals = stored.normals;
    input.uvs = primitive.uv0;
    input.uv1 = primitive.uv1;
    input.colors = primitive.colors;
    input.embeddings = stored.embeddings;
    input.indices = primitive.indices;
    input.refinable = refinable;
    return input;
}

Status CharacterAssetAccess::finish(CharacterAsset& asset, Vector<StoredPrimitive> stored) {
    const anim::Model& model = *asset.model_;
    for (StoredPrimitive& sp : stored) {
        const anim::Primitive& primitive = model.meshes[sp.mesh].primitives[sp.primitive];
        SkeletonLattice& skeleton_lattice = asset.skeleton_lattices_[sp.skeleton_lattice];
        const std::uint32_t n = primitive.vertex_count();
        Vector<std::uint32_t> direct_vertices;
        std::uint32_t lattice_vertex_count = 0;
        Vector<lattice::Embedding> lattice_embeddings = sp.embeddings;
        for (std::uint32_t v = 0; v < n; ++v) {
            const float weight = sp.direct_weight[v];
            if (weight > 0.0f) direct_vertices.push_back(v);
            if (weight == 0.0f) ++lattice_vertex_count;
            if (weight == 1.0f) lattice_embeddings[v].cell = lattice::outside_cell;
        }
        Result<lattice::CellGroupedEmbeddings> grouped = lattice::CellGroupedEmbeddings::create(
            skeleton_lattice.lattice.dims(), lattice_embeddings, primitive.positions);
        if (!grouped) return grouped.status();
        // Per group of direct vertices (consecutive, at most kBoundsGroups groups), per joint.
        const std::uint32_t per_vertex = primitive.influences.per_vertex;
        const std::size_t group = bounds_group_size(direct_vertices.size());
        // Joints index the lattice's joints from here on.
        const std::span<const std::uint32_t> joint_map = skeleton_lattice.joint_map(sp.skin);
        Vector<std::int32_t> bounds_of_joint(skeleton_lattice.joints.size(), -1);
        Vector<JointBounds> direct_bounds;
        for (std::size_t first = 0; first < direct_vertices.size(); first += group) {
            std::fill(bounds_of_joint.begin(), bounds_of_joint.end(), -1);
            const std::size_t end = std::min(direct_vertices.size(), first + group);
            for (std::size_t d = first; d < end; ++d) {
                const std::uint32_t v = direct_vertices[d];
                for (std::uint32_t k = 0; k < per_vertex; ++k) {
                    if (primitive.influences.weights[v * per_vertex + k] == 0.0f) continue;
                    const std::uint32_t joint =
                        joint_map[primitive.influences.joints[v * per_vertex + k]];
                    if (bounds_of_joint[joint] < 0) {
                        bounds_of_joint[joint] = static_cast<std::int32_t>(direct_bounds.size());
                        direct_bounds.push_back({joint, {}});
                    }
                    extend_morphable(direct_bounds[std::size_t(bounds_of_joint[joint])].local,
                                     primitive, v);
                }
            }
        }
        anim::Primitive direct_part = select_vertices(primitive, sp.normals, direct_vertices);
        for (std::uint16_t& joint : direct_part.influences.joints)
            joint = static_cast<std::uint16_t>(joint_map[joint]);
        // Triangles with a vertex off the lattice (direct weight above zero) are not refined.
        Vector<std::uint8_t> refinable;
        (void)refine_input(primitive, sp, refinable);
        const refine::RefineMesh& refine_mesh = *sp.refine_mesh;
        const refine::RefineOptions refine_options =
            refinement_budgets(asset.options_, refine_mesh.triangle_count(), sp.refine_peaks);
        Vector<CellPatch> patches =
            bound_patches(skeleton_lattice.lattice, primitive, sp.embeddings, sp.direct_weight,
                          refinable, asset.options_.refinement, refine_mesh.rest_affine());
        asset.primitives_.push_back(LatticePrimitive{
            sp.mesh, sp.primitive, sp.skin, sp.skeleton_lattice, std::move(sp.embeddings),
            std::move(sp.direct_weight), std::move(sp.normals), std::move(direct_vertices),
            std::move(direct_part), std::move(grouped).value(), lattice_vertex_count,
            std::move(*sp.refine_mesh), sp.refine_peaks, refine_options, std::move(patches),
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
            if (lp.mesh == instance.mesh && lp.skin == std::uint32_t(instance.skin)) {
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

std::int32_t CharacterAsset::lattice_primitive(std::uint32_t mesh_instance,
                                               std::uint32_t primitive) const {
    if (mesh_instance >= first_primitive_.size() || first_primitive_[mesh_instance] < 0) {
        return -1;
    }
    const auto first = static_cast<std::uint32_t>(first_primitive_[mesh_instance]);
    for (std::uint32_t n = first; n < primitives_.size(); ++n) {
        if (primitives_[n].mesh != primitives_[first].mesh ||
            primitives_[n].skin != primitives_[first].skin) {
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
