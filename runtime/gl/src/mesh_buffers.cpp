#include <algorithm>
#include <cmath>

#include "latticeskin/common/finite.h"
#include "objects.h"

namespace latticeskin::gl {

namespace {

constexpr float kStuTolerance = 1e-5f;

// Which streams the layout has, by attribute.
std::array<bool, kAttributeCount> layout_streams(const MeshLayout& layout) {
    std::array<bool, kAttributeCount> present{};
    present[kAttributePosition] = present[kAttributeNormal] = true;
    present[kAttributeUv] = layout.uvs;
    const bool embedded = layout.lattice.nx != 0;
    present[kAttributeLatticeNormal] = present[kAttributeCell] = present[kAttributeStu] = embedded;
    present[kAttributeJoints] = present[kAttributeWeights] = layout.joint_count > 0;
    present[kAttributeBlend] = layout.blend;
    present[kAttributeColor] = layout.colors;
    present[kAttributeUv1] = layout.uv1;
    return present;
}

std::size_t stream_size(const VertexStreams& streams, VertexAttribute attribute) {
    switch (attribute) {
        case kAttributePosition: return streams.positions.size();
        case kAttributeNormal: return streams.normals.size();
        case kAttributeLatticeNormal: return streams.lattice_normals.size();
        case kAttributeUv: return streams.uvs.size();
        case kAttributeCell: return streams.cells.size();
        case kAttributeStu: return streams.stu.size();
        case kAttributeJoints: return streams.joints.size();
        case kAttributeWeights: return streams.weights.size();
        case kAttributeBlend: return streams.blend.size();
        case kAttributeColor: return streams.colors.size();
        case kAttributeUv1: return streams.uv1.size();
    }
    return 0;
}

const char* stream_name(VertexAttribute attribute) {
    switch (attribute) {
        case kAttributePosition: return "positions";
        case kAttributeNormal: return "normals";
        case kAttributeLatticeNormal: return "lattice_normals";
        case kAttributeUv: return "uvs";
        case kAttributeCell: return "cells";
        case kAttributeStu: return "stu";
        case kAttributeJoints: return "joints";
        case kAttributeWeights: return "weights";
        case kAttributeBlend: return "blend";
        case kAttributeColor: return "colors";
        case kAttributeUv1: return "uv1";
    }
    return "?";
}

Status validate_vertex(const MeshLayout& layout, const VertexStreams& s, std::uint32_t v) {
    const auto bad = [v](const char* what) {
        return invalid_argument(format("GL: upload_vertices: vertex %u: %s", v, what));
    };
    if (!is_finite(s.positions[v])) return bad("position is not finite");
    if (!is_finite(s.normals[v])) return bad("normal is not finite");
    if (!s.uvs.empty() && !is_finite(s.uvs[v])) return bad("uv is not finite");
    if (!s.uv1.empty() && !is_finite(s.uv1[v])) return bad("uv1 is not finite");
    if (!s.colors.empty() && !is_finite(s.colors[v])) return bad("colour is not finite");
    if (!s.cells.empty() && s.cells[v] != kOutsideLattice) {
        const std::uint32_t cells = layout.lattice.cell_count();
        if (s.cells[v] >= cells) {
            return invalid_argument(
                format("GL: upload_vertices: vertex %u: cell %u is outside the lattice's %u cells",
                       v, s.cells[v], cells));
        }
        const glm::vec3 stu = s.stu[v];
        if (!is_finite(stu) || glm::any(glm::lessThan(stu, glm::vec3(-kStuTolerance))) ||
            glm::any(glm::greaterThan(stu, glm::vec3(1.0f + kStuTolerance)))) {
            return invalid_argument(
                format("GL: upload_vertices: vertex %u: (s,t,u) = (%g, %g, %g) is outside [0,1]^3",
                       v, stu.x, stu.y, stu.z));
        }
        if (!is_finite(s.lattice_normals[v])) return bad("lattice normal is not finite");
    }
    if (!s.joints.empty()) {
        for (int i = 0; i < 4; ++i) {
            if (s.joints[v][i] >= layout.joint_count) {
                return invalid_argument(format(
                    "GL: upload_vertices: vertex %u: joint %u is beyond the skin's %u joints", v,
                    static_cast<unsigned>(s.joints[v][i]), layout.joint_count));
            }
        }
        if (!is_finite(s.weights[v])) return bad("weights are not finite");
    }
    if (!s.blend.empty() && !(s.blend[v] >= 0.0f && s.blend[v] <= 1.0f)) {
        return bad("blend is not in [0,1]");
    }
    return {};
}

const void* stream_data(const MeshBuffers::Impl& impl, const VertexStreams& s,
                        VertexAttribute attribute) {
    switch (attribute) {
        case kAttributePosition: return s.positions.data();
        case kAttributeNormal: return s.normals.data();
        case kAttributeLatticeNormal: return impl.lattice_normals.data();
        case kAttributeUv: return s.uvs.data();
        case kAttributeCell: return impl.packed_cells.data();
        case kAttributeStu: return s.stu.data();
        case kAttributeJoints: return s.joints.data();
        case kAttributeWeights: return s.weights.data();
        case kAttributeBlend: return s.blend.data();
        case kAttributeColor: return s.colors.data();
        case kAttributeUv1: return s.uv1.data();
    }
    return nullptr;
}

// The shaders' cell encoding (lattice.glsl).
std::uint32_t pack_cell(const LatticeShape& lattice, std::uint32_t cell) {
    if (cell == kOutsideLattice) return 0x80000000u;
    const auto cx = static_cast<std::uint32_t>(lattice.nx - 3);
    const auto cy = static_cast<std::uint32_t>(lattice.ny - 3);
    return (cell % cx) | ((cell / cx) % cy) << 10 | (cell / (cx * cy)) << 20;
}

Status check_ranges(const char* what, std::uint32_t size, std::span<const VertexRange> ranges) {
    for (std::size_t r = 0; r < ranges.size(); ++r) {
        if (ranges[r].first > size || ranges[r].count > size - ranges[r].first) {
            return invalid_argument(format("GL: %s: dirty range %zu [%u, +%u) exceeds the %u given",
                                           what, r, ranges[r].first, ranges[r].count, size));
        }
    }
    return {};
}

}  // namespace

StreamFormat stream_format(VertexAttribute attribute) {
    switch (attribute) {
        case kAttributeUv:
        case kAttributeUv1: return {2, GL_FLOAT, false, 8};
        case kAttributeColor: return {4, GL_FLOAT, false, 16};
        case kAttributeCell: return {1, GL_UNSIGNED_INT, true, 4};
        case kAttributeJoints: return {4, GL_UNSIGNED_SHORT, true, 8};
        case kAttributeWeights: return {4, GL_FLOAT, false, 16};
        case kAttributeBlend: return {1, GL_FLOAT, false, 4};
        default: return {3, GL_FLOAT, false, 12};
    }
}

const char* to_string(Deformation deformation) {
    switch (deformation) {
        case Deformation::lattice: return "lattice";
        case Deformation::direct: return "direct";
        case Deformation::blend: return "blend";
        case Deformation::none: return "none";
    }
    return "?";
}

void write_buffer(const GlFunctions& gl, GLuint buffer, std::size_t capacity_bytes,
                  const void* data, std::size_t bytes) {
    gl.BindBuffer(GL_COPY_WRITE_BUFFER, buffer);
    gl.BufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(capacity_bytes), nullptr,
                  GL_STREAM_DRAW);
    gl.BufferSubData(GL_COPY_WRITE_BUFFER, 0, static_cast<GLsizeiptr>(bytes), data);
}

MeshBuffers::MeshBuffers(UniquePtr<Impl> impl) : impl_(std::move(impl)) {}
MeshBuffers::MeshBuffers(MeshBuffers&&) noexcept = default;
MeshBuffers& MeshBuffers::operator=(MeshBuffers&&) noexcept = default;
MeshBuffers::~MeshBuffers() = default;

const MeshLayout& MeshBuffers::layout() const {
    return impl_->layout;
}
std::uint32_t MeshBuffers::vertex_count() const {
    return impl_->vertex_count;
}
std::uint32_t MeshBuffers::index_count() const {
    return impl_->index_count;
}
std::span<const IndexRange> MeshBuffers::draw_ranges(Deformation deformation) const {
    return impl_->ranges[static_cast<std::size_t>(deformation)];
}
std::uint32_t MeshBuffers::vertex_array() const {
    return impl_->vertex_array.id();
}
std::uint32_t MeshBuffers::index_buffer() const {
    return impl_->indices.id();
}
std::uint32_t MeshBuffers::stream_buffer(VertexAttribute attribute) const {
    return impl_->streams[attribute].id();
}

Status MeshBuffers::upload_vertices(const VertexStreams& streams,
                                    std::span<const VertexRange> dirty) {
    Impl& m = *impl_;
    const GlFunctions& gl = *m.gl;
    const std::array<bool, kAttributeCount> present = layout_streams(m.layout);
    const std::size_t count = streams.positions.size();
    if (count == 0 || count >= 0x80000000u) {
        return invalid_argument(format("GL: upload_vertices: %zu vertices", count));
    }
    for (int a = 0; a < kAttributeCount; ++a) {
        const auto attribute = static_cast<VertexAttribute>(a);
        const std::size_t size = stream_size(streams, attribute);
        if (present[a] ? size != count : size != 0) {
            return invalid_argument(format(
                "GL: upload_vertices: stream %s has %zu elements, the mesh's layout needs %zu",
                stream_name(attribute), size, present[a] ? count : 0));
        }
    }
    const auto n = static_cast<std::uint32_t>(count);
    LATTICESKIN_RETURN_IF_ERROR(check_ranges("upload_vertices", n, dirty));
    const bool grow = n > m.vertex_capacity;
    const VertexRange everything{0, n};
    const std::span<const VertexRange> ranges = grow ? std::span(&everything, 1) : dirty;
    for (const VertexRange& range : ranges) {
        for (std::uint32_t v = range.first; v < range.first + range.count; ++v) {
            LATTICESKIN_RETURN_IF_ERROR(validate_vertex(m.layout, streams, v));
        }
    }

    if (present[kAttributeCell]) {
        m.packed_cells.resize(std::max<std::size_t>(m.packed_cells.size(), n));
        m.lattice_normals.resize(std::max<std::size_t>(m.lattice_normals.size(), n));
        for (const VertexRange& range : ranges) {
            for (std::uint32_t v = range.first; v < range.first + range.count; ++v) {
                m.packed_cells[v] = pack_cell(m.layout.lattice, streams.cells[v]);
                m.lattice_normals[v] = streams.cells[v] == kOutsideLattice
                                           ? streams.normals[v]
                                           : streams.lattice_normals[v];
            }
        }
    }
    if (grow) m.vertex_capacity = std::max(n, m.vertex_capacity + m.vertex_capacity / 2);
    const CopyWriteBindingGuard binding(gl);
    for (int a = 0; a < kAttributeCount; ++a) {
        if (!present[a]) continue;
        const auto attribute = static_cast<VertexAttribute>(a);
        const std::size_t stride = stream_format(attribute).bytes;
        const auto* data = static_cast<const std::byte*>(stream_data(m, streams, attribute));
        gl.BindBuffer(GL_COPY_WRITE_BUFFER, m.streams[a].id());
        if (grow) {
            gl.BufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(m.vertex_capacity * stride),
                          nullptr, GL_DYNAMIC_DRAW);
        }
        for (const VertexRange& range : ranges) {
            gl.BufferSubData(GL_COPY_WRITE_BUFFER, static_cast<GLintptr>(range.first * stride),
                             static_cast<GLsizeiptr>(range.count * stride),
                             data + range.first * stride);
        }
    }
    m.vertex_count = n;
    return {};
}

Status MeshBuffers::upload_indices(std::span<const std::uint32_t> indices,
                                   std::span<const IndexRange> dirty) {
    Impl& m = *impl_;
    const GlFunctions& gl = *m.gl;
    if (indices.size() >= 0x80000000u) {
        return invalid_argument(format("GL: upload_indices: %zu indices", indices.size()));
    }
    const auto n = static_cast<std::uint32_t>(indices.size());
    for (std::size_t r = 0; r < dirty.size(); ++r) {
        if (dirty[r].first > n || dirty[r].count > n - dirty[r].first) {
            return invalid_argument(
                format("GL: upload_indices: dirty range %zu [%u, +%u) exceeds the %u indices given",
                       r, dirty[r].first, dirty[r].count, n));
        }
    }
    const bool grow = n > m.index_capacity;
    const IndexRange everything{0, n};
    const std::span<const IndexRange> ranges = grow ? std::span(&everything, 1) : dirty;
    for (const IndexRange& range : ranges) {
        for (std::uint32_t i = range.first; i < range.first + range.count; ++i) {
            if (indices[i] >= m.vertex_count) {
                return invalid_argument(format(
                    "GL: upload_indices: index %u is vertex %u, beyond the %u vertices uploaded", i,
                    indices[i], m.vertex_count));
            }
        }
    }
    const CopyWriteBindingGuard binding(gl);
    gl.BindBuffer(GL_COPY_WRITE_BUFFER, m.indices.id());
    if (grow) {
        m.index_capacity = std::max(n, m.index_capacity + m.index_capacity / 2);
        gl.BufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(m.index_capacity * 4u), nullptr,
                      GL_DYNAMIC_DRAW);
    }
    for (const IndexRange& range : ranges) {
        gl.BufferSubData(GL_COPY_WRITE_BUFFER, static_cast<GLintptr>(range.first * 4u),
                         static_cast<GLsizeiptr>(range.count * 4u), indices.data() + range.first);
    }
    m.index_count = n;
    return {};
}

Status MeshBuffers::set_draw_ranges(Deformation deformation, std::span<const IndexRange> ranges) {
    for (std::size_t r = 0; r < ranges.size(); ++r) {
        if (ranges[r].count % 3 != 0) {
            return invalid_argument(
                format("GL: set_draw_ranges(%s): range %zu has %u indices, not "
                       "whole triangles",
                       to_string(deformation), r, ranges[r].count));
        }
    }
    impl_->ranges[static_cast<int>(deformation)].assign(ranges.begin(), ranges.end());
    return {};
}

// Called by Renderer::create_mesh under a StateGuard: the vertex array and its streams.
void set_up_vertex_array(MeshBuffers::Impl& m) {
    const GlFunctions& gl = *m.gl;
    const std::array<bool, kAttributeCount> present = layout_streams(m.layout);
    m.vertex_array = GlVertexArray(gl);
    m.indices = GlBuffer(gl);
    gl.BindVertexArray(m.vertex_array.id());
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.indices.id());
    for (int a = 0; a < kAttributeCount; ++a) {
        if (!present[a]) continue;
        const auto attribute = static_cast<VertexAttribute>(a);
        const StreamFormat format = stream_format(attribute);
        m.streams[a] = GlBuffer(gl);
        gl.BindBuffer(GL_ARRAY_BUFFER, m.streams[a].id());
        if (format.integer) {
            gl.VertexAttribIPointer(attribute, format.components, format.type, 0, nullptr);
        } else {
            gl.VertexAttribPointer(attribute, format.components, format.type, GL_FALSE, 0, nullptr);
        }
        gl.EnableVertexAttribArray(attribute);
    }
}

}  // namespace latticeskin::gl
