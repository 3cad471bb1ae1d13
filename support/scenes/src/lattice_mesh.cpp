#include "latticeskin/demo/lattice_mesh.h"

#include <algorithm>

namespace latticeskin::demo {

namespace {

constexpr int kKinds = 3;  // Deformation::lattice, direct, blend

}  // namespace

void four_heaviest(const anim::SkinInfluences& influences, std::uint32_t vertex_count,
                   std::vector<glm::u16vec4>& joints, std::vector<glm::vec4>& weights) {
    joints.assign(vertex_count, glm::u16vec4(0));
    weights.assign(vertex_count, glm::vec4(1.0f, 0.0f, 0.0f, 0.0f));
    const std::uint32_t per_vertex = influences.per_vertex;
    const std::uint32_t kept = std::min(per_vertex, 4u);
    for (std::uint32_t v = 0; v < vertex_count && kept > 0; ++v) {
        glm::u16vec4 j(0);
        glm::vec4 w(0.0f);
        for (std::uint32_t k = 0; k < kept; ++k) {
            j[static_cast<int>(k)] = influences.joints[std::size_t(v) * per_vertex + k];
            w[static_cast<int>(k)] = influences.weights[std::size_t(v) * per_vertex + k];
        }
        const float sum = w.x + w.y + w.z + w.w;
        if (sum > 0.0f) {
            joints[v] = j;
            weights[v] = w / sum;
        }
    }
}

LatticeMesh::LatticeMesh(gl::MeshBuffers buffers, std::shared_ptr<const DirectSkin> skin,
                         std::uint32_t vertex_capacity, std::uint32_t triangle_capacity)
    : buffers_(std::move(buffers)), skin_(std::move(skin)) {
    positions_.resize(vertex_capacity);
    normals_.resize(vertex_capacity, glm::vec3(0.0f, 0.0f, 1.0f));
    stu_.resize(vertex_capacity);
    lattice_normals_.resize(vertex_capacity);
    uvs_.resize(vertex_capacity);
    cells_.resize(vertex_capacity, gl::kOutsideLattice);
    if (skin_) {
        // Static: the skin of the first vertices; later ones (midpoints) follow the lattice,
        // with a harmless unit weight on joint 0 so the blend program's skinned half is finite.
        joints_.resize(vertex_capacity, glm::u16vec4(0));
        weights_.resize(vertex_capacity, glm::vec4(1.0f, 0.0f, 0.0f, 0.0f));
        blend_.resize(vertex_capacity, 0.0f);
        const std::size_t own = std::min<std::size_t>(skin_->direct_weight.size(), vertex_capacity);
        std::copy_n(skin_->joints.begin(), own, joints_.begin());
        std::copy_n(skin_->weights.begin(), own, weights_.begin());
        std::copy_n(skin_->direct_weight.begin(), own, blend_.begin());
    }
    kinds_.resize(triangle_capacity, static_cast<std::uint8_t>(gl::Deformation::lattice));
    vertex_ranges_.reserve(vertex_capacity / 2 + 1);
    index_ranges_.reserve(triangle_capacity / 2 + 1);
    for (std::vector<gl::IndexRange>& runs : draw_ranges_)
        runs.reserve(triangle_capacity / 2 + 1);
}

Result<LatticeMesh> LatticeMesh::create(gl::Renderer& renderer, const gl::LatticeShape& lattice,
                                        std::uint32_t vertex_capacity,
                                        std::uint32_t triangle_capacity,
                                        std::shared_ptr<const DirectSkin> skin) {
    if (vertex_capacity == 0 || triangle_capacity == 0) {
        return invalid_argument(format("lattice mesh: room for %u vertices and %u triangles",
                                       vertex_capacity, triangle_capacity));
    }
    if (skin && (skin->joints.size() != skin->direct_weight.size() ||
                 skin->weights.size() != skin->direct_weight.size())) {
        return invalid_argument(
            format("lattice mesh: %zu direct weights, %zu joints and %zu weights",
                   skin->direct_weight.size(), skin->joints.size(), skin->weights.size()));
    }
    gl::MeshLayout layout;
    layout.lattice = lattice;
    layout.uvs = true;
    if (skin) {
        layout.joint_count = std::max(skin->joint_count, 1u);
        layout.blend = true;
    }
    Result<gl::MeshBuffers> buffers = renderer.create_mesh(layout);
    if (!buffers) return buffers.status();
    return LatticeMesh(std::move(buffers).value(), std::move(skin), vertex_capacity,
                       triangle_capacity);
}

gl::VertexStreams LatticeMesh::streams(std::uint32_t count) const {
    gl::VertexStreams s;
    s.positions = std::span(positions_).first(count);
    s.normals = std::span(normals_).first(count);
    s.uvs = std::span(uvs_).first(count);
    s.cells = std::span(cells_).first(count);
    s.stu = std::span(stu_).first(count);
    s.lattice_normals = std::span(lattice_normals_).first(count);
    if (skin_) {
        s.joints = std::span(joints_).first(count);
        s.weights = std::span(weights_).first(count);
        s.blend = std::span(blend_).first(count);
    }
    return s;
}

std::uint8_t LatticeMesh::classify(std::span<const std::uint32_t> indices,
                                   std::uint32_t triangle) const {
    std::uint32_t on_skin = 0, fully_direct = 0;
    for (std::uint32_t c = 0; c < 3; ++c) {
        const std::uint32_t v = indices[3 * triangle + c];
        const float w = v < skin_->direct_weight.size() ? skin_->direct_weight[v] : 0.0f;
        on_skin += w > 0.0f;
        fully_direct += w == 1.0f;
    }
    const gl::Deformation kind = fully_direct == 3 ? gl::Deformation::direct
                                 : on_skin > 0     ? gl::Deformation::blend
                                                   : gl::Deformation::lattice;
    return static_cast<std::uint8_t>(kind);
}

Status LatticeMesh::partition() {
    for (std::vector<gl::IndexRange>& runs : draw_ranges_)
        runs.clear();
    std::uint32_t per_kind[kKinds] = {};
    for (std::uint32_t t = 0; t < triangle_count_;) {
        const std::uint8_t kind = kinds_[t];
        std::uint32_t end = t + 1;
        while (end < triangle_count_ && kinds_[end] == kind)
            ++end;
        draw_ranges_[kind].push_back({3 * t, 3 * (end - t)});
        per_kind[kind] += end - t;
        t = end;
    }
    counts_.draw_ranges = 0;
    for (int k = 0; k < kKinds; ++k) {
        LATTICESKIN_RETURN_IF_ERROR(
            buffers_.set_draw_ranges(static_cast<gl::Deformation>(k), draw_ranges_[k]));
        counts_.draw_ranges += static_cast<std::uint32_t>(draw_ranges_[k].size());
    }
    counts_.lattice = per_kind[static_cast<int>(gl::Deformation::lattice)];
    counts_.direct = per_kind[static_cast<int>(gl::Deformation::direct)];
    counts_.blend = per_kind[static_cast<int>(gl::Deformation::blend)];
    return {};
}

Status LatticeMesh::update(std::span<const refine::RefineVertex> base,
                           std::span<const refine::RefineVertex> added,
                           std::span<const latticeskin::refine::IndexRange> dirty_vertices,
                           std::span<const std::uint32_t> indices,
                           std::span<const latticeskin::refine::IndexRange> dirty_indices) {
    const auto vertex_count = static_cast<std::uint32_t>(base.size() + added.size());
    const auto index_count = static_cast<std::uint32_t>(indices.size());
    if (vertex_count == 0 || vertex_count > positions_.size() || index_count % 3 != 0 ||
        index_count / 3 > kinds_.size()) {
        return invalid_argument(
            format("lattice mesh: %u vertices and %u indices for room for %zu and %zu triangles",
                   vertex_count, index_count, positions_.size(), kinds_.size()));
    }
    const latticeskin::refine::IndexRange all_vertices{0, vertex_count};
    const latticeskin::refine::IndexRange all_indices{0, index_count};
    if (!uploaded_) {  // the first upload sends everything, whatever the source says is dirty
        dirty_vertices = std::span(&all_vertices, 1);
        dirty_indices = std::span(&all_indices, 1);
    }
    vertex_ranges_.clear();
    for (const latticeskin::refine::IndexRange& range : dirty_vertices) {
        if (range.begin >= range.end) continue;
        if (range.end > vertex_count) {
            return invalid_argument(format("lattice mesh: dirty vertices [%u, %u) of %u",
                                           range.begin, range.end, vertex_count));
        }
        for (std::uint32_t v = range.begin; v < range.end; ++v) {
            const refine::RefineVertex& vertex = v < base.size() ? base[v] : added[v - base.size()];
            positions_[v] = vertex.rest_position;
            normals_[v] = vertex.rest_normal;
            uvs_[v] = vertex.uv;
            cells_[v] = vertex.embedding.cell;
            stu_[v] = vertex.embedding.stu;
            lattice_normals_[v] = vertex.lattice_normal;
        }
        vertex_ranges_.push_back({range.begin, range.end - range.begin});
    }
    if (!vertex_ranges_.empty() || vertex_count != vertex_count_) {
        LATTICESKIN_RETURN_IF_ERROR(
            buffers_.upload_vertices(streams(vertex_count), vertex_ranges_));
        vertex_count_ = vertex_count;
    }

    index_ranges_.clear();
    for (const latticeskin::refine::IndexRange& range : dirty_indices) {
        if (range.begin >= range.end) continue;
        if (range.end > index_count || range.begin % 3 != 0 || range.end % 3 != 0) {
            return invalid_argument(format("lattice mesh: dirty indices [%u, %u) of %u",
                                           range.begin, range.end, index_count));
        }
        index_ranges_.push_back({range.begin, range.end - range.begin});
    }
    const std::uint32_t triangle_count = index_count / 3;
    if (index_ranges_.empty() && triangle_count == triangle_count_) {
        uploaded_ = true;
        return {};
    }
    LATTICESKIN_RETURN_IF_ERROR(buffers_.upload_indices(indices, index_ranges_));
    if (skin_) {
        for (const gl::IndexRange& range : index_ranges_) {
            for (std::uint32_t t = range.first / 3; t < (range.first + range.count) / 3; ++t)
                kinds_[t] = classify(indices, t);
        }
    }
    triangle_count_ = triangle_count;
    uploaded_ = true;
    return partition();
}

Status LatticeMesh::set_rest(std::span<const std::uint32_t> vertices,
                             std::span<const glm::vec3> positions,
                             std::span<const glm::vec3> normals) {
    if (positions.size() != vertices.size() || normals.size() != vertices.size()) {
        return invalid_argument(
            format("lattice mesh: set_rest: %zu positions and %zu normals for "
                   "%zu vertices",
                   positions.size(), normals.size(), vertices.size()));
    }
    vertex_ranges_.clear();
    for (std::size_t i = 0; i < vertices.size(); ++i) {
        const std::uint32_t v = vertices[i];
        if (v >= vertex_count_) {
            return invalid_argument(
                format("lattice mesh: set_rest: vertex %u of %u", v, vertex_count_));
        }
        positions_[v] = positions[i];
        normals_[v] = normals[i];
        if (!vertex_ranges_.empty() &&
            vertex_ranges_.back().first + vertex_ranges_.back().count == v) {
            ++vertex_ranges_.back().count;
        } else {
            vertex_ranges_.push_back({v, 1});
        }
    }
    if (vertex_ranges_.empty()) return {};
    return buffers_.upload_vertices(streams(vertex_count_), vertex_ranges_);
}

}  // namespace latticeskin::demo
