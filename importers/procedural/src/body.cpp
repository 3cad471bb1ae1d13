#include "latticeskin/procedural/body.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <unordered_map>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "assemble.h"

namespace latticeskin::procedural {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr std::uint32_t kInfluences = 4;
constexpr std::size_t kMaxGridPoints = std::size_t(1) << 21;

// The point of segment a..b closest to p, as the parameter along it (0 at a).
float closest_parameter(const glm::vec3& a, const glm::vec3& b, const glm::vec3& p) {
    const glm::vec3 ab = b - a;
    const float length2 = glm::dot(ab, ab);
    return length2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / length2, 0.0f, 1.0f) : 0.0f;
}

// Polynomial smooth minimum: min(a, b) where they differ by more than k, a fillet within k.
float smooth_min(float a, float b, float k) {
    if (k <= 0.0f) return std::min(a, b);
    const float h = std::max(k - std::abs(a - b), 0.0f) / k;
    return std::min(a, b) - 0.25f * h * h * k;
}

glm::vec3 field_gradient(std::span<const BodyPart> parts, float smoothing, const glm::vec3& p,
                         float step) {
    glm::vec3 g;
    for (int axis = 0; axis < 3; ++axis) {
        glm::vec3 d(0.0f);
        d[axis] = step;
        g[axis] = implicit_body_field(parts, smoothing, p + d) -
                  implicit_body_field(parts, smoothing, p - d);
    }
    return g / (2.0f * step);
}

// Newton steps along the gradient onto the zero set.
glm::vec3 project_to_surface(std::span<const BodyPart> parts, float smoothing, glm::vec3 p,
                             float step) {
    for (int i = 0; i < 3; ++i) {
        const float f = implicit_body_field(parts, smoothing, p);
        const glm::vec3 g = field_gradient(parts, smoothing, p, step);
        const float g2 = glm::dot(g, g);
        if (!(g2 > 1e-12f)) break;
        p -= g * (f / g2);
    }
    return p;
}

std::int64_t determinant(const glm::ivec3& a, const glm::ivec3& b, const glm::ivec3& c) {
    return std::int64_t(a.x) * (std::int64_t(b.y) * c.z - std::int64_t(b.z) * c.y) -
           std::int64_t(a.y) * (std::int64_t(b.x) * c.z - std::int64_t(b.z) * c.x) +
           std::int64_t(a.z) * (std::int64_t(b.x) * c.y - std::int64_t(b.y) * c.x);
}

// Marching tetrahedra over a grid of field samples: every cube splits into the six
// tetrahedra around its main diagonal (the Kuhn triangulation, whose face diagonals agree
// between neighbouring cubes), and the zero set of the field's linear interpolant in each
// tetrahedron is a triangle or a quad. A sample is inside when negative, so no sample lies on
// the surface, and the grid's border is outside: the triangles bound the inside region, a
// closed 2-manifold. Each triangle is wound by the sign of its tetrahedron's (exact, integer)
// orientation so that its normal points from the inside corners to the outside ones.
class Polygoniser {
public:
    Polygoniser(const glm::ivec3& points, Vector<float> values, const glm::vec3& origin, float cell)
        : points_(points), values_(std::move(values)), origin_(origin), cell_(cell) {}

    void run(anim::Primitive& primitive) {
        // Corners of a cube by bits (x = 1, y = 2, z = 4); each tetrahedron walks from corner 0
        // to corner 7 along one permutation of the axes.
        static constexpr std::array<std::array<int, 4>, 6> kTetrahedra = {{
            {0, 1, 3, 7},
            {0, 1, 5, 7},
            {0, 2, 3, 7},
            {0, 2, 6, 7},
            {0, 4, 5, 7},
            {0, 4, 6, 7},
        }};
        for (int z = 0; z + 1 < points_.z; ++z) {
            for (int y = 0; y + 1 < points_.y; ++y) {
                for (int x = 0; x + 1 < points_.x; ++x) {
                    std::array<glm::ivec3, 8> corner;
                    for (int c = 0; c < 8; ++c)
                        corner[c] = {x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1)};
                    for (const std::array<int, 4>& t : kTetrahedra) {
                        tetrahedron({corner[t[0]], corner[t[1]], corner[t[2]], corner[t[3]]},
                                    primitive);
                    }
                }
            }
        }
    }

private:
    std::size_t index(const glm::ivec3& g) const {
        return (std::size_t(g.z) * points_.y + g.y) * points_.x + g.x;
    }
    bool inside(const glm::ivec3& g) const { return values_[index(g)] < 0.0f; }

    // The vertex where the surface crosses the grid edge from inside corner `in` to outside
    // corner `out`, shared by every tetrahedron around the edge.
    std::uint32_t crossing(const glm::ivec3& in, const glm::ivec3& out,
                           anim::Primitive& primitive) {
        const std::size_t a = index(in), b = index(out);
        const std::uint64_t key = std::uint64_t(std::min(a, b)) * values_.size() + std::max(a, b);
        const auto [found, added] =
            vertices_.emplace(key, static_cast<std::uint32_t>(primitive.positions.size()));
        if (added) {
            const float fa = values_[a], fb = values_[b];
            // Kept off the corners so that no two crossings coincide; relaxation moves them.
            const float t = std::clamp(fa / (fa - fb), 0.02f, 0.98f);
            primitive.positions.push_back(origin_ +
                                          cell_ * glm::mix(glm::vec3(in), glm::vec3(out), t));
        }
        return found->second;
    }

    void tetrahedron(const std::array<glm::ivec3, 4>& c, anim::Primitive& primitive) {
        std::array<int, 4> in{}, out{};
        int ins = 0, outs = 0;
        for (int i = 0; i < 4; ++i) {
            if (inside(c[i])) {
                in[ins++] = i;
            } else {
                out[outs++] = i;
            }
        }
        Vector<std::uint32_t>& indices = primitive.indices;
        if (ins == 1 || ins == 3) {
            // One corner alone on its side: a triangle on its three edges. Its normal points
            // away from that corner when det(edges from it) > 0; away from the inside corner,
            // towards the outside one.
            const int alone = ins == 1 ? in[0] : out[0];
            const std::array<int, 3> others = ins == 1 ? std::array<int, 3>{out[0], out[1], out[2]}
                                                       : std::array<int, 3>{in[0], in[1], in[2]};
            const std::int64_t d = determinant(c[others[0]] - c[alone], c[others[1]] - c[alone],
                                               c[others[2]] - c[alone]);
            std::array<std::uint32_t, 3> v;
            for (int k = 0; k < 3; ++k) {
                v[k] = ins == 1 ? crossing(c[alone], c[others[k]], primitive)
                                : crossing(c[others[k]], c[alone], primitive);
            }
            if ((d > 0) == (ins == 1)) {
                indices.insert(indices.end(), {v[0], v[1], v[2]});
            } else {
                indices.insert(indices.end(), {v[0], v[2], v[1]});
            }
        } else if (ins == 2) {
            // A quad on edges ik, il, jl, jk (in that cycle); outward when det(j-i, k-i, l-i) > 0.
            const glm::ivec3 &i = c[in[0]], &j = c[in[1]], &k = c[out[0]], &l = c[out[1]];
            const std::uint32_t ik = crossing(i, k, primitive), il = crossing(i, l, primitive);
            const std::uint32_t jl = crossing(j, l, primitive), jk = crossing(j, k, primitive);
            if (determinant(j - i, k - i, l - i) > 0) {
                indices.insert(indices.end(), {ik, il, jl, ik, jl, jk});
            } else {
                indices.insert(indices.end(), {ik, jl, il, ik, jk, jl});
            }
        }
    }

    glm::ivec3 points_;
    Vector<float> values_;
    glm::vec3 origin_;
    float cell_;
    std::unordered_map<std::uint64_t, std::uint32_t> vertices_;
};

// The radius of the part a point lies on (the one whose surface is nearest), at that point.
float local_radius(std::span<const BodyPart> parts, const glm::vec3& p) {
    float best = 1e30f, radius = 0.0f;
    for (const BodyPart& part : parts) {
        const float s = closest_parameter(part.a, part.b, p);
        const float r = part.radius_a + s * (part.radius_b - part.radius_a);
        const float d = glm::length(p - glm::mix(part.a, part.b, s)) - r;
        if (d < best) {
            best = d;
            radius = r;
        }
    }
    return radius;
}

// Edge collapses, shortest edges (relative to their target length) first, down to about
// `segments_around` edges around each part: marching tetrahedra leave about four vertices per
// cell-sized square, far more than a limb's silhouette needs where it does not bend, and the
// refinement adds them back where it does. A collapse keeps the mesh a closed manifold of the
// same topology (the link condition: the edge's two ends share exactly the two opposite
// vertices, each of which keeps at least three neighbours), flips no triangle, makes no edge
// longer than 1.6 times its target, and puts the merged vertex on the surface.
class Simplifier {
public:
    Simplifier(const ImplicitBodyDesc& desc, anim::Primitive& primitive)
        : desc_(desc),
          positions_(primitive.positions),
          incident_(positions_.size()),
          alive_vertex_(positions_.size(), 1) {
        for (std::size_t i = 0; i < primitive.indices.size(); i += 3) {
            const auto t = static_cast<std::uint32_t>(triangles_.size());
            triangles_.push_back(
                {primitive.indices[i], primitive.indices[i + 1], primitive.indices[i + 2]});
            for (int k = 0; k < 3; ++k)
                incident_[primitive.indices[i + k]].push_back(t);
        }
        alive_triangle_.assign(triangles_.size(), 1);
    }

    void run(anim::Primitive& primitive) {
        for (int pass = 0; pass < 30; ++pass) {
            Vector<std::pair<float, std::pair<std::uint32_t, std::uint32_t>>> edges;
            for (std::size_t t = 0; t < triangles_.size(); ++t) {
                if (!alive_triangle_[t]) continue;
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t a = triangles_[t][k], b = triangles_[t][(k + 1) % 3];
                    if (a < b && ratio(a, b) < kCollapseBelow)
                        edges.push_back({ratio(a, b), {a, b}});
                }
            }
            std::sort(edges.begin(), edges.end());
            std::size_t collapsed = 0;
            for (const auto& edge : edges) {
                const auto [a, b] = edge.second;
                if (alive_vertex_[a] && alive_vertex_[b] && ratio(a, b) < kCollapseBelow)
                    collapsed += collapse(a, b);
            }
            if (collapsed == 0) break;
        }
        // Compacted in the original order: deterministic.
        Vector<std::uint32_t> remap(positions_.size(), 0);
        primitive.positions.clear();
        for (std::size_t v = 0; v < positions_.size(); ++v) {
            if (!alive_vertex_[v]) continue;
            remap[v] = static_cast<std::uint32_t>(primitive.positions.size());
            primitive.positions.push_back(positions_[v]);
        }
        primitive.indices.clear();
        for (std::size_t t = 0; t < triangles_.size(); ++t) {
            if (!alive_triangle_[t]) continue;
            for (const std::uint32_t v : triangles_[t])
                primitive.indices.push_back(remap[v]);
        }
    }

private:
    static constexpr float kCollapseBelow = 0.8f;
    static constexpr float kLongest = 1.6f;

    float target(const glm::vec3& p) const {
        return std::min(2.0f * kPi * local_radius(desc_.parts, p) / desc_.segments_around,
                        desc_.longest_edge);
    }
    float ratio(std::uint32_t a, std::uint32_t b) const {
        const glm::vec3 pa = positions_[a], pb = positions_[b];
        return glm::length(pa - pb) / target(0.5f * (pa + pb));
    }

    // The vertices sharing a live triangle with v, sorted.
    Vector<std::uint32_t> neighbours(std::uint32_t v) const {
        Vector<std::uint32_t> result;
        for (const std::uint32_t t : incident_[v]) {
            if (!alive_triangle_[t]) continue;
            for (const std::uint32_t w : triangles_[t])
                if (w != v) result.push_back(w);
        }
        std::sort(result.begin(), result.end());
        result.erase(std::unique(result.begin(), result.end()), result.end());
        return result;
    }

    bool collapse(std::uint32_t a, std::uint32_t b) {
        Vector<std::uint32_t> shared_triangles, opposite;
        for (const std::uint32_t t : incident_[a]) {
            if (!alive_triangle_[t]) continue;
            const std::array<std::uint32_t, 3>& c = triangles_[t];
            if (c[0] != b && c[1] != b && c[2] != b) continue;
            shared_triangles.push_back(t);
            for (const std::uint32_t w : c)
                if (w != a && w != b) opposite.push_back(w);
        }
        if (shared_triangles.size() != 2) return false;
        std::sort(opposite.begin(), opposite.end());
        const Vector<std::uint32_t> na = neighbours(a), nb = neighbours(b);
        Vector<std::uint32_t> common;
        std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(),
                              std::back_inserter(common));
        if (common != opposite) return false;
        for (const std::uint32_t w : opposite)
            if (neighbours(w).size() <= 3) return false;

        const glm::vec3 merged =
            project_to_surface(desc_.parts, desc_.smoothing, 0.5f * (positions_[a] + positions_[b]),
                               0.05f * desc_.cell);
        const float longest = kLongest * target(merged);
        for (const std::uint32_t v : {a, b}) {
            for (const std::uint32_t t : incident_[v]) {
                if (!alive_triangle_[t] || t == shared_triangles[0] || t == shared_triangles[1])
                    continue;
                std::array<glm::vec3, 3> before, after;
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t w = triangles_[t][k];
                    before[k] = positions_[w];
                    after[k] = w == a || w == b ? merged : positions_[w];
                    if ((w != a && w != b) && glm::length(positions_[w] - merged) > longest)
                        return false;
                }
                const glm::vec3 n0 = glm::cross(before[1] - before[0], before[2] - before[0]);
                const glm::vec3 n1 = glm::cross(after[1] - after[0], after[2] - after[0]);
                if (!(glm::dot(n0, n1) > 0.2f * glm::length(n0) * glm::length(n1))) return false;
            }
        }
        for (const std::uint32_t t : shared_triangles)
            alive_triangle_[t] = 0;
        for (const std::uint32_t t : incident_[b]) {
            if (!alive_triangle_[t]) continue;
            for (std::uint32_t& w : triangles_[t])
                if (w == b) w = a;
            incident_[a].push_back(t);
        }
        incident_[b].clear();
        alive_vertex_[b] = 0;
        positions_[a] = merged;
        return true;
    }

    const ImplicitBodyDesc& desc_;
    Vector<glm::vec3> positions_;
    Vector<std::array<std::uint32_t, 3>> triangles_;
    Vector<Vector<std::uint32_t>> incident_;
    Vector<char> alive_triangle_, alive_vertex_;
};

// Moves every vertex halfway to the mean of its neighbours, then back onto the surface.
void relax(const ImplicitBodyDesc& desc, anim::Primitive& primitive) {
    const std::size_t n = primitive.positions.size();
    Vector<Vector<std::uint32_t>> neighbours(n);
    for (std::size_t t = 0; t + 2 < primitive.indices.size(); t += 3) {
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t a = primitive.indices[t + e];
            const std::uint32_t b = primitive.indices[t + (e + 1) % 3];
            // Each edge of a closed mesh appears once in each direction: one insert per side.
            neighbours[a].push_back(b);
        }
    }
    const float step = 0.05f * desc.cell;
    Vector<glm::vec3> moved(n);
    for (std::uint32_t iteration = 0; iteration < desc.relax_iterations; ++iteration) {
        for (std::size_t v = 0; v < n; ++v) {
            glm::vec3 mean(0.0f);
            for (const std::uint32_t w : neighbours[v])
                mean += primitive.positions[w];
            const glm::vec3 target =
                neighbours[v].empty()
                    ? primitive.positions[v]
                    : glm::mix(primitive.positions[v], mean / float(neighbours[v].size()), 0.5f);
            moved[v] = project_to_surface(desc.parts, desc.smoothing, target, step);
        }
        primitive.positions.swap(moved);
    }
}

// Whether the straight line from surface point p to q stays inside the body (within
// `tolerance` of the field), sampled every half cell.
bool sees(const ImplicitBodyDesc& desc, const glm::vec3& p, const glm::vec3& q, float tolerance) {
    const int samples =
        std::max(2, static_cast<int>(std::ceil(glm::length(q - p) / (0.5f * desc.cell))));
    for (int s = 1; s <= samples; ++s) {
        const glm::vec3 x = glm::mix(p, q, float(s) / float(samples));
        if (implicit_body_field(desc.parts, desc.smoothing, x) > tolerance) return false;
    }
    return true;
}

// Up to kInfluences bones per vertex, weighted by (nearest distance / distance)^4 to the
// bones' segments among those the vertex sees through the inside (all bones when it sees none).
void skin_weights(const ImplicitBodyDesc& desc, anim::Primitive& primitive) {
    anim::SkinInfluences& influences = primitive.influences;
    influences.per_vertex = kInfluences;
    const std::size_t n = primitive.positions.size();
    influences.joints.assign(n * kInfluences, 0);
    influences.weights.assign(n * kInfluences, 0.0f);
    const std::size_t bones = desc.bones.size();
    Vector<float> distance(bones);
    Vector<bool> visible(bones);
    Vector<std::uint32_t> order(bones);
    for (std::size_t v = 0; v < n; ++v) {
        const glm::vec3 p = primitive.positions[v];
        bool any = false;
        for (std::size_t b = 0; b < bones; ++b) {
            const BodyBone& bone = desc.bones[b];
            const glm::vec3 q =
                glm::mix(bone.head, bone.tail, closest_parameter(bone.head, bone.tail, p));
            distance[b] = std::max(glm::length(p - q), 1e-6f);
            visible[b] = sees(desc, p, q, 0.5f * desc.cell);
            any = any || visible[b];
        }
        float nearest = 1e30f;
        for (std::size_t b = 0; b < bones; ++b) {
            if (!any) visible[b] = true;
            if (visible[b]) nearest = std::min(nearest, distance[b]);
        }
        for (std::uint32_t b = 0; b < bones; ++b)
            order[b] = b;
        std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            return visible[a] != visible[b] ? bool(visible[a]) : distance[a] < distance[b];
        });
        float sum = 0.0f;
        const std::size_t kept = std::min<std::size_t>(kInfluences, bones);
        for (std::size_t k = 0; k < kept && visible[order[k]]; ++k) {
            const float r = nearest / distance[order[k]];
            const float w = r * r * r * r;
            influences.joints[v * kInfluences + k] = static_cast<std::uint16_t>(order[k]);
            influences.weights[v * kInfluences + k] = w;
            sum += w;
        }
        for (std::size_t k = 0; k < kInfluences; ++k)
            influences.weights[v * kInfluences + k] /= sum;
    }
}

}  // namespace

float implicit_body_field(std::span<const BodyPart> parts, float smoothing, const glm::vec3& p) {
    float field = 1e30f;
    for (const BodyPart& part : parts) {
        const float s = closest_parameter(part.a, part.b, p);
        const float d = glm::length(p - glm::mix(part.a, part.b, s)) -
                        (part.radius_a + s * (part.radius_b - part.radius_a));
        field = field == 1e30f ? d : smooth_min(field, d, smoothing);
    }
    return field;
}

Result<anim::Model> build_implicit_body(const ImplicitBodyDesc& desc) {
    if (desc.parts.empty()) return invalid_argument(desc.name + ": no parts");
    if (desc.bones.empty()) return invalid_argument(desc.name + ": no bones");
    if (!(desc.cell > 0.0f) || !(desc.smoothing >= 0.0f) || !(desc.segments_around >= 0.0f) ||
        !(desc.longest_edge > 0.0f) ||
        !std::isfinite(desc.cell + desc.smoothing + desc.segments_around + desc.longest_edge))
        return invalid_argument(desc.name +
                                ": needs a positive cell and longest edge, a non-negative "
                                "smoothing and segments around, all finite");
    if (desc.keys_per_period < 2 || !(desc.period > 0.0f))
        return invalid_argument(desc.name + ": needs a positive period and at least 2 keys");
    glm::vec3 low(1e30f), high(-1e30f);
    for (std::size_t i = 0; i < desc.parts.size(); ++i) {
        const BodyPart& part = desc.parts[i];
        if (!(part.radius_a > 0.0f) || !(part.radius_b > 0.0f) ||
            !std::isfinite(part.radius_a + part.radius_b +
                           glm::dot(part.a + part.b, glm::vec3(1.0f))))
            return invalid_argument(format("%s: parts[%zu]: needs finite ends and positive radii",
                                           desc.name.c_str(), i));
        const float r = std::max(part.radius_a, part.radius_b);
        low = glm::min(low, glm::min(part.a, part.b) - r);
        high = glm::max(high, glm::max(part.a, part.b) + r);
    }
    for (std::size_t b = 0; b < desc.bones.size(); ++b) {
        const BodyBone& bone = desc.bones[b];
        if (bone.parent >= std::int32_t(b) || bone.parent < -1)
            return invalid_argument(format("%s: bones[%zu]: parent %d is not an earlier bone",
                                           desc.name.c_str(), b, bone.parent));
        if (!std::isfinite(glm::dot(bone.head + bone.tail + bone.swing_axis, glm::vec3(1.0f)) +
                           bone.offset + bone.amplitude + bone.phase) ||
            glm::length(bone.swing_axis) == 0.0f)
            return invalid_argument(format("%s: bones[%zu]: needs finite values and a swing axis",
                                           desc.name.c_str(), b));
    }

    // The grid: the parts' bounds, grown by the smoothing (which only adds flesh within it) and
    // two cells, so that its border lies outside.
    const float margin = desc.smoothing + 2.0f * desc.cell;
    const glm::vec3 origin = low - margin;
    const glm::vec3 extent = high + margin - origin;
    const glm::ivec3 points = glm::ivec3(glm::ceil(extent / desc.cell)) + 1;
    const std::size_t count = std::size_t(points.x) * points.y * points.z;
    if (count > kMaxGridPoints)
        return invalid_argument(format("%s: a cell of %g needs %zu grid points (at most %zu)",
                                       desc.name.c_str(), double(desc.cell), count,
                                       kMaxGridPoints));
    Vector<float> values(count);
    for (int z = 0; z < points.z; ++z) {
        for (int y = 0; y < points.y; ++y) {
            for (int x = 0; x < points.x; ++x) {
                const glm::vec3 p = origin + desc.cell * glm::vec3(x, y, z);
                values[(std::size_t(z) * points.y + y) * points.x + x] =
                    implicit_body_field(desc.parts, desc.smoothing, p);
            }
        }
    }

    anim::Primitive primitive;
    Polygoniser(points, std::move(values), origin, desc.cell).run(primitive);
    if (primitive.indices.empty())
        return invalid_argument(desc.name + ": the surface is empty at this cell size");
    if (desc.segments_around > 0.0f) Simplifier(desc, primitive).run(primitive);
    relax(desc, primitive);
    primitive.normals.resize(primitive.positions.size());
    for (std::size_t v = 0; v < primitive.positions.size(); ++v) {
        primitive.normals[v] = glm::normalize(
            field_gradient(desc.parts, desc.smoothing, primitive.positions[v], 0.05f * desc.cell));
    }
    skin_weights(desc, primitive);

    anim::Model model;
    anim::Skin skin;
    anim::AnimationClip clip;
    clip.name = desc.clip_name;
    Vector<float> key_times(desc.keys_per_period);
    for (std::uint32_t k = 0; k < desc.keys_per_period; ++k)
        key_times[k] = desc.period * float(k) / float(desc.keys_per_period - 1);
    for (std::size_t b = 0; b < desc.bones.size(); ++b) {
        const BodyBone& bone = desc.bones[b];
        anim::Transform rest;
        rest.translation =
            bone.parent < 0 ? bone.head : bone.head - desc.bones[std::size_t(bone.parent)].head;
        const std::uint32_t joint = model.skeleton.add_joint(bone.name, bone.parent, rest);
        skin.joints.push_back(joint);
        skin.inverse_bind_matrices.push_back(glm::translate(glm::mat4(1.0f), -bone.head));
        if (bone.amplitude == 0.0f && bone.offset == 0.0f) continue;
        Vector<float> rotations;
        for (const float t : key_times) {
            const float angle =
                bone.offset + bone.amplitude * std::sin(2.0f * kPi * t / desc.period + bone.phase);
            const glm::quat q = glm::angleAxis(angle, glm::normalize(bone.swing_axis));
            rotations.insert(rotations.end(), {q.x, q.y, q.z, q.w});
        }
        clip.add_track(anim::TrackPath::rotation, anim::Interpolation::linear, joint, 4, key_times,
                       rotations);
    }
    LATTICESKIN_RETURN_IF_ERROR(assemble_model(model, std::move(primitive), std::move(skin),
                                               std::move(clip), desc.name, desc.color));
    return model;
}

ImplicitBodyDesc default_body() {
    ImplicitBodyDesc desc;
    desc.name = "body";
    desc.clip_name = "walk";
    desc.period = 1.2f;
    desc.smoothing = 0.05f;
    desc.cell = 0.03f;
    const auto part = [&](glm::vec3 a, glm::vec3 b, float ra, float rb) {
        desc.parts.push_back({a, b, ra, rb});
    };
    // The torso: pelvis, belly and chest, shoulders; then the neck and the head.
    part({-0.07f, 0.97f, 0.0f}, {0.07f, 0.97f, 0.0f}, 0.13f, 0.13f);
    part({0.0f, 1.0f, 0.0f}, {0.0f, 1.28f, 0.0f}, 0.13f, 0.15f);
    part({-0.15f, 1.38f, 0.0f}, {0.15f, 1.38f, 0.0f}, 0.09f, 0.09f);
    part({0.0f, 1.4f, 0.0f}, {0.0f, 1.56f, 0.01f}, 0.055f, 0.05f);
    part({0.0f, 1.64f, 0.02f}, {0.0f, 1.72f, 0.0f}, 0.11f, 0.1f);
    // A-posed arms (upper arm, forearm, hand) and legs (thigh, shin, foot): +x is the left.
    for (const float side : {1.0f, -1.0f}) {
        part({0.2f * side, 1.4f, 0.0f}, {0.34f * side, 1.18f, 0.0f}, 0.06f, 0.05f);
        part({0.34f * side, 1.18f, 0.0f}, {0.45f * side, 0.97f, 0.02f}, 0.05f, 0.04f);
        part({0.45f * side, 0.97f, 0.02f}, {0.48f * side, 0.9f, 0.03f}, 0.045f, 0.04f);
        part({0.11f * side, 0.9f, 0.0f}, {0.13f * side, 0.5f, 0.0f}, 0.085f, 0.062f);
        part({0.13f * side, 0.5f, 0.0f}, {0.14f * side, 0.1f, -0.01f}, 0.06f, 0.045f);
        part({0.14f * side, 0.07f, -0.03f}, {0.15f * side, 0.04f, 0.15f}, 0.05f, 0.04f);
    }
    const auto bone = [&](const char* name, std::int32_t parent, glm::vec3 head, glm::vec3 tail,
                          glm::vec3 axis, float offset, float amplitude, float phase) {
        desc.bones.push_back({name, parent, head, tail, axis, offset, amplitude, phase});
    };
    const glm::vec3 x(1, 0, 0), y(0, 1, 0);
    // Turning about +x by a positive angle swings a limb pointing down backwards (towards -z).
    bone("hips", -1, {0, 0.97f, 0}, {0, 1.12f, 0}, y, 0.0f, 0.08f, 0.0f);
    bone("chest", 0, {0, 1.12f, 0}, {0, 1.4f, 0}, y, 0.0f, 0.1f, kPi);
    bone("head", 1, {0, 1.45f, 0}, {0, 1.7f, 0.01f}, x, 0.0f, 0.05f, 0.5f * kPi);
    for (const float side : {1.0f, -1.0f}) {
        const bool left = side > 0.0f;
        const float phase = left ? 0.0f : kPi;
        const auto parent = static_cast<std::int32_t>(desc.bones.size());
        // The arm swings against the leg of its side; the elbow bends more when it is ahead.
        bone(left ? "upper_arm_l" : "upper_arm_r", 1, {0.2f * side, 1.4f, 0},
             {0.34f * side, 1.18f, 0}, x, 0.0f, 0.4f, phase);
        bone(left ? "forearm_l" : "forearm_r", parent, {0.34f * side, 1.18f, 0},
             {0.47f * side, 0.92f, 0.03f}, x, -0.55f, 0.35f, phase);
        const auto hip = static_cast<std::int32_t>(desc.bones.size());
        // The thigh swings forward while the knee, bent most as the leg passes under the hips,
        // carries the foot through.
        bone(left ? "thigh_l" : "thigh_r", 0, {0.11f * side, 0.9f, 0}, {0.13f * side, 0.5f, 0}, x,
             0.0f, -0.45f, phase);
        bone(left ? "shin_l" : "shin_r", hip, {0.13f * side, 0.5f, 0}, {0.14f * side, 0.1f, -0.01f},
             x, 0.5f, 0.5f, phase + 0.5f * kPi);
        bone(left ? "foot_l" : "foot_r", hip + 1, {0.14f * side, 0.08f, -0.01f},
             {0.15f * side, 0.04f, 0.15f}, x, 0.0f, 0.2f, phase - 0.5f * kPi);
    }
    return desc;
}

}  // namespace latticeskin::procedural
