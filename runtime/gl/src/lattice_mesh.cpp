#include "latticeskin/gl/lattice_mesh.h"
#include "latticeskin/common/memory.h"

#include <algorithm>

#include "latticeskin/gl/renderer.h"
#include "triangle_partition.h"

namespace latticeskin::gl {

namespace {

// Index buffer regions, in order, and the program that draws each.
constexpr std::uint8_t kLatticeRegion = 0;
constexpr std::uint8_t kBlendRegion = 1;
constexpr std::uint8_t kDirectRegion = 2;
constexpr Deformation kRegionDeformation[TrianglePartition::kKinds] = {
    Deformation::lattice, Deformation::blend, Deformation::direct};

int region_of(Deformation deformation) {
    switch (deformation) {
        case Deformation::lattice: return kLatticeRegion;
        case Deformation::blend: return kBlendRegion;
        case Deformation::direct: return kDirectRegion;
        case Deformation::none: break;
    }
    return -1;
}

std::uint8_t region_of_weight(float direct_weight) {
    return direct_weight == 1.0f  ? kDirectRegion
           : direct_weight > 0.0f ? kBlendRegion
                                  : kLatticeRegion;
}

// The 4 heaviest of a vertex's influences, renormalised (influences keep every JOINTS_n set,
// sorted by decreasing weight, so these are the first four): the GPU programs read 4.
void four_heaviest(const anim::SkinInfluences& influences, std::uint32_t vertex,
                   glm::u16vec4& joints, glm::vec4& weights) {
    joints = glm::u16vec4(0);
    weights = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
    const std::uint32_t per_vertex = influences.per_vertex;
    const std::uint32_t kept = std::min(per_vertex, 4u);
    glm::u16vec4 j(0);
    glm::vec4 w(0.0f);
    for (std::uint32_t k = 0; k < kept; ++k) {
        j[static_cast<int>(k)] = influences.joints[std::size_t(vertex) * per_vertex + k];
        w[static_cast<int>(k)] = influences.weights[std::size_t(vertex) * per_vertex + k];
    }
    const float sum = w.x + w.y + w.z + w.w;
    if (sum > 0.0f) {
        joints = j;
        weights = w / sum;
    }
}

}  // namespace

struct LatticeMesh::Impl {
    explicit Impl(MeshBuffers mesh) : buffers(std::move(mesh)) {}

    MeshBuffers buffers;
    bool skinned = false;            // skin streams
    std::uint32_t own = 0;           // own vertices
    std::uint32_t direct = 0;        // own vertices on direct skinning (slots [0, direct))
    std::uint32_t blended = 0;       // then the blended ones
    Vector<std::uint32_t> own_slot;  // per own vertex
    Vector<std::uint8_t> own_region;
    // The vertex streams as uploaded, in slot order, [0, capacity).
    Vector<glm::vec3> positions, normals, stu, lattice_normals;
    Vector<glm::vec2> uvs;
    Vector<glm::vec2> uv1;     // LatticeMeshStreams::uv1, else empty
    Vector<glm::vec4> colors;  // LatticeMeshStreams::colors, else empty
    Vector<std::uint32_t> cells;
    Vector<glm::u16vec4> joints;
    Vector<glm::vec4> weights;
    Vector<float> blend;
    Vector<std::uint32_t> indices;  // per triangle slot, in vertex slots
    TrianglePartition partition;
    std::uint32_t vertex_count = 0;
    std::uint32_t triangle_count = 0;
    bool uploaded = false;
    // Scratch, sized once.
    Vector<VertexRange> vertex_ranges;
    Vector<IndexRange> index_ranges;
    Vector<IndexRange> draw_range;

    std::uint32_t slot(std::uint32_t v) const { return v < own ? own_slot[v] : v; }
    std::uint8_t region(std::uint32_t v) const { return v < own ? own_region[v] : kLatticeRegion; }
    std::uint8_t classify(std::span<const std::uint32_t> refined, std::uint32_t t) const {
        const std::uint8_t a = region(refined[3 * t]), b = region(refined[3 * t + 1]),
                           c = region(refined[3 * t + 2]);
        if (a == kDirectRegion && b == kDirectRegion && c == kDirectRegion) return kDirectRegion;
        return a != kLatticeRegion || b != kLatticeRegion || c != kLatticeRegion ? kBlendRegion
                                                                                 : kLatticeRegion;
    }
    VertexStreams streams(std::uint32_t count) const {
        VertexStreams s;
        s.positions = std::span(positions).first(count);
        s.normals = std::span(normals).first(count);
        s.uvs = std::span(uvs).first(count);
        if (!uv1.empty()) s.uv1 = std::span(uv1).first(count);
        if (!colors.empty()) s.colors = std::span(colors).first(count);
        s.cells = std::span(cells).first(count);
        s.stu = std::span(stu).first(count);
        s.lattice_normals = std::span(lattice_normals).first(count);
        if (skinned) {
            s.joints = std::span(joints).first(count);
            s.weights = std::span(weights).first(count);
            s.blend = std::span(blend).first(count);
        }
        return s;
    }
};

LatticeMesh::LatticeMesh(UniquePtr<Impl> impl) : impl_(std::move(impl)) {}
LatticeMesh::LatticeMesh(LatticeMesh&&) noexcept = default;
LatticeMesh& LatticeMesh::operator=(LatticeMesh&&) noexcept = default;
LatticeMesh::~LatticeMesh() = default;

Result<LatticeMesh> LatticeMesh::create(Renderer& renderer, const LatticeShape& lattice,
                                        std::uint32_t own_vertices, std::uint32_t vertex_capacity,
                                        std::uint32_t triangle_capacity,
                                        const LatticeMeshSkin* skin,
                                        const LatticeMeshStreams& streams) {
    if (vertex_capacity == 0 || triangle_capacity == 0 || own_vertices > vertex_capacity) {
        return invalid_argument(
            format("GL: lattice mesh: %u own vertices, room for %u vertices and %u triangles",
                   own_vertices, vertex_capacity, triangle_capacity));
    }
    if (skin != nullptr &&
        (skin->direct_weight.size() != own_vertices || skin->influences == nullptr ||
         skin->influences->joints.size() !=
             std::size_t(own_vertices) * skin->influences->per_vertex)) {
        return invalid_argument(
            format("GL: lattice mesh: %zu direct weights or influences for %u own vertices",
                   skin->direct_weight.size(), own_vertices));
    }
    MeshLayout layout;
    layout.lattice = lattice;
    layout.uvs = true;
    layout.uv1 = streams.uv1;
    layout.colors = streams.colors;
    if (skin != nullptr) {
        layout.joint_count = std::max(skin->joint_count, 1u);
        layout.blend = true;
    }
    Result<MeshBuffers> buffers = renderer.create_mesh(layout);
    if (!buffers) return buffers.status();
    auto m = new_unique<Impl>(std::move(buffers).value());
    m->skinned = skin != nullptr;
    m->own = own_vertices;
    m->own_region.assign(own_vertices, kLatticeRegion);
    std::uint32_t per_region[TrianglePartition::kKinds] = {};
    for (std::uint32_t v = 0; v < own_vertices; ++v) {
        if (skin != nullptr) m->own_region[v] = region_of_weight(skin->direct_weight[v]);
        ++per_region[m->own_region[v]];
    }
    m->direct = per_region[kDirectRegion];
    m->blended = per_region[kBlendRegion];
    std::uint32_t next[TrianglePartition::kKinds] = {m->direct + m->blended, m->direct, 0};
    m->own_slot.resize(own_vertices);
    for (std::uint32_t v = 0; v < own_vertices; ++v)
        m->own_slot[v] = next[m->own_region[v]]++;
    m->positions.resize(vertex_capacity);
    m->normals.resize(vertex_capacity, glm::vec3(0.0f, 0.0f, 1.0f));
    m->stu.resize(vertex_capacity);
    m->lattice_normals.resize(vertex_capacity);
    m->uvs.resize(vertex_capacity);
    if (streams.uv1) m->uv1.resize(vertex_capacity);
    if (streams.colors) m->colors.resize(vertex_capacity, glm::vec4(1.0f));
    m->cells.resize(vertex_capacity, kOutsideLattice);
    if (skin != nullptr) {
        // The own vertices' skin; midpoints follow the lattice, with a harmless unit weight on
        // joint 0 so the blend program's skinned half is finite.
        m->joints.resize(vertex_capacity, glm::u16vec4(0));
        m->weights.resize(vertex_capacity, glm::vec4(1.0f, 0.0f, 0.0f, 0.0f));
        m->blend.resize(vertex_capacity, 0.0f);
        for (std::uint32_t v = 0; v < own_vertices; ++v) {
            const std::uint32_t s = m->own_slot[v];
            four_heaviest(*skin->influences, v, m->joints[s], m->weights[s]);
            m->blend[s] = skin->direct_weight[v];
        }
    }
    m->indices.resize(std::size_t(triangle_capacity) * 3);
    m->partition.reset(triangle_capacity);
    m->vertex_ranges.reserve(vertex_capacity + 1);
    m->index_ranges.reserve(triangle_capacity + 1);
    m->draw_range.reserve(1);
    return LatticeMesh(std::move(m));
}

Status LatticeMesh::update(std::span<const refine::RefineVertex> base,
                           std::span<const refine::RefineVertex> added,
                           std::span<const refine::IndexRange> dirty_vertices,
                           std::span<const std::uint32_t> refined,
                           std::span<const refine::IndexRange> dirty_indices,
                           const LatticeMeshAttributes& attributes) {
    Impl& m = *impl_;
    const auto n = static_cast<std::uint32_t>(base.size() + added.size());
    const auto index_count = static_cast<std::uint32_t>(refined.size());
    if (n < m.own || n > m.positions.size() || index_count % 3 != 0 ||
        index_count > m.indices.size()) {
        return invalid_argument(
            format("GL: lattice mesh: %u vertices (%u own) and %u indices for room for %zu "
                   "vertices and %zu triangles",
                   n, m.own, index_count, m.positions.size(), m.indices.size() / 3));
    }
    const auto stream_error = [&](const char* what, bool has, std::size_t base_count,
                                  std::size_t added_count) -> Status {
        const std::size_t want_base = has ? base.size() : 0, want_added = has ? added.size() : 0;
        if (base_count == want_base && added_count == want_added) return {};
        return invalid_argument(format(
            "GL: lattice mesh: %zu + %zu %s for %zu + %zu vertices (the mesh %s them)", base_count,
            added_count, what, base.size(), added.size(), has ? "has" : "does not have"));
    };
    LATTICESKIN_RETURN_IF_ERROR(stream_error("uv1 coordinates", !m.uv1.empty(),
                                             attributes.base_uv1.size(),
                                             attributes.added_uv1.size()));
    LATTICESKIN_RETURN_IF_ERROR(stream_error("colours", !m.colors.empty(),
                                             attributes.base_colors.size(),
                                             attributes.added_colors.size()));
    const refine::IndexRange all_vertices{0, n};
    const refine::IndexRange all_indices{0, index_count};
    if (!m.uploaded) {  // the first upload sends everything, whatever the source says is dirty
        dirty_vertices = std::span(&all_vertices, 1);
        dirty_indices = std::span(&all_indices, 1);
    }
    for (const refine::IndexRange& range : dirty_vertices) {
        if (range.begin < range.end && range.end > n) {
            return invalid_argument(format("GL: lattice mesh: dirty vertices [%u, %u) of %u",
                                           range.begin, range.end, n));
        }
    }
    for (const refine::IndexRange& range : dirty_indices) {
        if (range.begin < range.end &&
            (range.end > index_count || range.begin % 3 != 0 || range.end % 3 != 0)) {
            return invalid_argument(format("GL: lattice mesh: dirty indices [%u, %u) of %u",
                                           range.begin, range.end, index_count));
        }
        for (std::uint32_t i = range.begin; i < range.end; ++i) {
            if (refined[i] >= n) {
                return invalid_argument(
                    format("GL: lattice mesh: index %u is vertex %u of %u", i, refined[i], n));
            }
        }
    }

    m.vertex_ranges.clear();
    bool own_dirty = false;
    for (const refine::IndexRange& range : dirty_vertices) {
        if (range.begin >= range.end) continue;
        for (std::uint32_t v = range.begin; v < range.end; ++v) {
            const refine::RefineVertex& vertex = v < base.size() ? base[v] : added[v - base.size()];
            const std::uint32_t s = m.slot(v);
            m.positions[s] = vertex.rest_position;
            m.normals[s] = vertex.rest_normal;
            m.uvs[s] = vertex.uv;
            m.cells[s] = vertex.embedding.cell;
            m.stu[s] = vertex.embedding.stu;
            m.lattice_normals[s] = vertex.lattice_normal;
        }
        if (!m.uv1.empty()) {
            for (std::uint32_t v = range.begin; v < range.end; ++v) {
                m.uv1[m.slot(v)] = v < base.size() ? attributes.base_uv1[v]
                                                   : attributes.added_uv1[v - base.size()];
            }
        }
        if (!m.colors.empty()) {
            for (std::uint32_t v = range.begin; v < range.end; ++v) {
                m.colors[m.slot(v)] = v < base.size() ? attributes.base_colors[v]
                                                      : attributes.added_colors[v - base.size()];
            }
        }
        // Own vertices are scattered over [0, own): sent as one range; midpoints as they are.
        own_dirty |= range.begin < m.own;
        const std::uint32_t first = std::max(range.begin, m.own);
        if (first < range.end) m.vertex_ranges.push_back({first, range.end - first});
    }
    if (own_dirty) m.vertex_ranges.insert(m.vertex_ranges.begin(), VertexRange{0, m.own});
    if (!m.vertex_ranges.empty() || n != m.vertex_count) {
        LATTICESKIN_RETURN_IF_ERROR(m.buffers.upload_vertices(m.streams(n), m.vertex_ranges));
        m.vertex_count = n;
    }

    const std::uint32_t triangles = index_count / 3;
    for (std::uint32_t t = m.triangle_count; t-- > triangles;)
        m.partition.remove(t);
    for (const refine::IndexRange& range : dirty_indices) {
        for (std::uint32_t t = range.begin / 3; t < range.end / 3; ++t) {
            const std::uint8_t kind = m.classify(refined, t);
            if (m.partition.present(t)) {
                m.partition.update(t, kind);
            } else {
                m.partition.insert(t, kind);
            }
        }
    }
    m.triangle_count = triangles;
    m.uploaded = true;
    if (m.partition.count() != triangles) {
        return invalid_argument(
            format("GL: lattice mesh: %u triangles, of which only %u were ever reported dirty",
                   triangles, m.partition.count()));
    }
    const std::span<const std::uint32_t> slots = m.partition.dirty_slots();
    m.index_ranges.clear();
    for (const std::uint32_t s : slots) {
        const std::uint32_t t = m.partition.triangle_at(s);
        for (std::uint32_t c = 0; c < 3; ++c)
            m.indices[3 * s + c] = m.slot(refined[3 * t + c]);
        if (!m.index_ranges.empty() &&
            m.index_ranges.back().first + m.index_ranges.back().count == 3 * s) {
            m.index_ranges.back().count += 3;
        } else {
            m.index_ranges.push_back({3 * s, 3});
        }
    }
    m.partition.clear_dirty();
    if (m.index_ranges.empty() && index_count == m.buffers.index_count()) return {};
    LATTICESKIN_RETURN_IF_ERROR(
        m.buffers.upload_indices(std::span(m.indices).first(index_count), m.index_ranges));
    for (int r = 0; r < TrianglePartition::kKinds; ++r) {
        const std::uint32_t first = m.partition.begin(r), end = m.partition.begin(r + 1);
        m.draw_range.clear();
        if (first < end) m.draw_range.push_back({3 * first, 3 * (end - first)});
        LATTICESKIN_RETURN_IF_ERROR(m.buffers.set_draw_ranges(kRegionDeformation[r], m.draw_range));
    }
    return {};
}

Status LatticeMesh::set_rest(std::span<const std::uint32_t> own_vertices,
                             std::span<const glm::vec3> positions,
                             std::span<const glm::vec3> normals) {
    Impl& m = *impl_;
    if (positions.size() != own_vertices.size() || normals.size() != own_vertices.size()) {
        return invalid_argument(
            format("GL: lattice mesh: set_rest: %zu positions and %zu normals for %zu vertices",
                   positions.size(), normals.size(), own_vertices.size()));
    }
    std::uint32_t first = m.own, end = 0;
    for (std::size_t i = 0; i < own_vertices.size(); ++i) {
        const std::uint32_t v = own_vertices[i];
        if (v >= m.own || v >= m.vertex_count) {
            return invalid_argument(format("GL: lattice mesh: set_rest: vertex %u of %u own", v,
                                           std::min(m.own, m.vertex_count)));
        }
        const std::uint32_t s = m.own_slot[v];
        m.positions[s] = positions[i];
        m.normals[s] = normals[i];
        first = std::min(first, s);
        end = std::max(end, s + 1);
    }
    if (first >= end) return {};
    const VertexRange range{first, end - first};
    return m.buffers.upload_vertices(m.streams(m.vertex_count), std::span(&range, 1));
}

const MeshBuffers& LatticeMesh::buffers() const {
    return impl_->buffers;
}
std::uint32_t LatticeMesh::vertex_count() const {
    return impl_->vertex_count;
}
std::span<const std::uint32_t> LatticeMesh::own_vertex_slots() const {
    return impl_->own_slot;
}

VertexRange LatticeMesh::vertices(Deformation deformation) const {
    const Impl& m = *impl_;
    switch (deformation) {
        case Deformation::direct: return {0, m.direct};
        case Deformation::blend: return {m.direct, m.blended};
        case Deformation::lattice:
            return {m.direct + m.blended,
                    m.vertex_count - std::min(m.vertex_count, m.direct + m.blended)};
        case Deformation::none: break;
    }
    return {};
}

std::uint32_t LatticeMesh::triangles(Deformation deformation) const {
    const int r = region_of(deformation);
    if (r < 0) return 0;
    return impl_->partition.begin(r + 1) - impl_->partition.begin(r);
}

std::uint32_t LatticeMesh::draw_calls() const {
    std::uint32_t calls = 0;
    for (int r = 0; r < TrianglePartition::kKinds; ++r)
        calls += impl_->partition.begin(r + 1) > impl_->partition.begin(r);
    return calls;
}

}  // namespace latticeskin::gl
