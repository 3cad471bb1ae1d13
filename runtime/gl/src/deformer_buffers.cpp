#include <algorithm>
#include <cmath>

#include "latticeskin/common/memory.h"
#include "objects.h"

namespace latticeskin::gl {

DeformerBuffers::DeformerBuffers(UniquePtr<Impl> impl) : impl_(std::move(impl)) {}
DeformerBuffers::DeformerBuffers(DeformerBuffers&&) noexcept = default;
DeformerBuffers& DeformerBuffers::operator=(DeformerBuffers&&) noexcept = default;
DeformerBuffers::~DeformerBuffers() = default;

const LatticeShape& DeformerBuffers::lattice() const {
    return impl_->lattice;
}
std::uint32_t DeformerBuffers::joint_capacity() const {
    return impl_->joint_capacity;
}

Status DeformerBuffers::set_control_points(std::span<const glm::vec3> control_points) {
    Impl& d = *impl_;
    if (control_points.size() != d.lattice.control_point_count()) {
        return invalid_argument(
            format("GL: set_control_points: %zu control points for a %dx%dx%d lattice",
                   control_points.size(), d.lattice.nx, d.lattice.ny, d.lattice.nz));
    }
    for (std::size_t i = 0; i < control_points.size(); ++i) {
        const glm::vec3& p = control_points[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            return invalid_argument(
                format("GL: set_control_points: control point %zu is not finite", i));
        }
    }
    for (std::size_t i = 0; i < control_points.size(); ++i) {
        d.control_points[i] = glm::vec4(control_points[i], 1.0f);
    }
    d.has_control_points = true;
    ++d.control_point_version;
    return {};
}

Status DeformerBuffers::set_skinning_matrices(std::span<const glm::mat4> skinning_matrices) {
    Impl& d = *impl_;
    if (skinning_matrices.size() > d.joint_capacity) {
        return invalid_argument(format("GL: set_skinning_matrices: %zu joint matrices, capacity %u",
                                       skinning_matrices.size(), d.joint_capacity));
    }
    for (std::size_t j = 0; j < skinning_matrices.size(); ++j) {
        for (int c = 0; c < 4; ++c) {
            for (int r = 0; r < 4; ++r) {
                if (!std::isfinite(skinning_matrices[j][c][r])) {
                    return invalid_argument(
                        format("GL: set_skinning_matrices: joint matrix %zu is not finite", j));
                }
            }
        }
    }
    std::copy(skinning_matrices.begin(), skinning_matrices.end(), d.skinning_matrices.begin());
    d.joint_count = static_cast<std::uint32_t>(skinning_matrices.size());
    ++d.joint_version;
    return {};
}

void bind_control_points(DeformerBuffers::Impl& d, FfdPath path, GLuint uniform_binding,
                         GLuint texture_unit) {
    const GlFunctions& gl = *d.gl;
    const std::size_t bytes = d.control_points.size() * sizeof(glm::vec4);
    const bool stale = d.uploaded[static_cast<int>(path)] != d.control_point_version;
    d.uploaded[static_cast<int>(path)] = d.control_point_version;
    switch (path) {
        case FfdPath::uniform:
            if (!d.uniform_block) d.uniform_block = GlBuffer(gl);
            // The whole declared block is allocated: a bound range smaller than the block is
            // undefined behaviour.
            if (stale) {
                write_buffer(gl, d.uniform_block.id(), d.uniform_capacity * sizeof(glm::vec4),
                             d.control_points.data(), bytes);
            }
            gl.BindBufferBase(GL_UNIFORM_BUFFER, uniform_binding, d.uniform_block.id());
            break;
        case FfdPath::buffer: {
            // Rows (ffd_buffer.glsl): per point, its xyz and the next three points' (clamped at
            // the end), 12 floats, so a cell's x-row is 3 fetches.
            const std::size_t n = d.control_points.size();
            if (stale || !d.point_buffer) {
                d.point_rows.resize(n * 12);
                for (std::size_t i = 0; i < n; ++i) {
                    for (std::size_t k = 0; k < 4; ++k) {
                        const glm::vec4& p = d.control_points[std::min(i + k, n - 1)];
                        std::copy_n(&p.x, 3, &d.point_rows[12 * i + 3 * k]);
                    }
                }
            }
            const std::size_t row_bytes = d.point_rows.size() * sizeof(float);
            gl.ActiveTexture(GL_TEXTURE0 + texture_unit);
            if (!d.point_buffer) {
                d.point_buffer = GlBuffer(gl);
                d.point_buffer_texture = GlTexture(gl);
                write_buffer(gl, d.point_buffer.id(), row_bytes, d.point_rows.data(), row_bytes);
                gl.BindTexture(GL_TEXTURE_BUFFER, d.point_buffer_texture.id());
                gl.TexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, d.point_buffer.id());
            } else if (stale) {
                write_buffer(gl, d.point_buffer.id(), row_bytes, d.point_rows.data(), row_bytes);
            }
            gl.BindTexture(GL_TEXTURE_BUFFER, d.point_buffer_texture.id());
            break;
        }
        case FfdPath::texture:
            gl.ActiveTexture(GL_TEXTURE0 + texture_unit);
            gl.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
            for (const GLenum parameter :
                 {GL_UNPACK_ROW_LENGTH, GL_UNPACK_IMAGE_HEIGHT, GL_UNPACK_SKIP_ROWS,
                  GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SKIP_IMAGES, GL_UNPACK_SWAP_BYTES}) {
                gl.PixelStorei(parameter, 0);
            }
            gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
            if (!d.point_texture) {
                d.point_texture = GlTexture(gl);
                gl.BindTexture(GL_TEXTURE_3D, d.point_texture.id());
                gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
                gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
                gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
                for (const GLenum wrap :
                     {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R}) {
                    gl.TexParameteri(GL_TEXTURE_3D, wrap, GL_CLAMP_TO_EDGE);
                }
                gl.TexImage3D(GL_TEXTURE_3D, 0, GL_RGBA32F, d.lattice.nx, d.lattice.ny,
                              d.lattice.nz, 0, GL_RGBA, GL_FLOAT, d.control_points.data());
            } else {
                gl.BindTexture(GL_TEXTURE_3D, d.point_texture.id());
                if (stale) {
                    gl.TexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, d.lattice.nx, d.lattice.ny,
                                     d.lattice.nz, GL_RGBA, GL_FLOAT, d.control_points.data());
                }
            }
            break;
    }
}

void bind_skinning_matrices(DeformerBuffers::Impl& d, GLuint uniform_binding) {
    const GlFunctions& gl = *d.gl;
    if (!d.joint_block) d.joint_block = GlBuffer(gl);
    if (d.joints_uploaded != d.joint_version) {
        d.joints_uploaded = d.joint_version;
        write_buffer(gl, d.joint_block.id(), d.joint_capacity * sizeof(glm::mat4),
                     d.skinning_matrices.data(), d.joint_count * sizeof(glm::mat4));
    }
    gl.BindBufferBase(GL_UNIFORM_BUFFER, uniform_binding, d.joint_block.id());
}

void bind_cage(DeformerBuffers::Impl& d) {
    const GlFunctions& gl = *d.gl;
    if (!d.cage_vertex_array) {
        const LatticeShape& l = d.lattice;
        Vector<std::uint32_t> edges;
        const auto index = [&](int i, int j, int k) {
            return static_cast<std::uint32_t>(i + l.nx * (j + l.ny * k));
        };
        for (int k = 0; k < l.nz; ++k) {
            for (int j = 0; j < l.ny; ++j) {
                for (int i = 0; i < l.nx; ++i) {
                    if (i + 1 < l.nx)
                        edges.insert(edges.end(), {index(i, j, k), index(i + 1, j, k)});
                    if (j + 1 < l.ny)
                        edges.insert(edges.end(), {index(i, j, k), index(i, j + 1, k)});
                    if (k + 1 < l.nz)
                        edges.insert(edges.end(), {index(i, j, k), index(i, j, k + 1)});
                }
            }
        }
        d.cage_vertex_array = GlVertexArray(gl);
        d.cage_indices = GlBuffer(gl);
        gl.BindVertexArray(d.cage_vertex_array.id());
        gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.cage_indices.id());
        gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(edges.size() * 4u),
                      edges.data(), GL_STATIC_DRAW);
        d.cage_index_count = static_cast<std::uint32_t>(edges.size());
    }
    gl.BindVertexArray(d.cage_vertex_array.id());
}

}  // namespace latticeskin::gl
