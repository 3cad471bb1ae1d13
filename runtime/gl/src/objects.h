// What the public GL objects hold, shared by the files that implement them.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <utility>

#include <glm/glm.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/gl/deformed_vertices.h"
#include "latticeskin/gl/deformer_buffers.h"
#include "latticeskin/gl/functions.h"
#include "latticeskin/gl/instance_batch.h"
#include "latticeskin/gl/mesh_buffers.h"
#include "latticeskin/gl/renderer.h"
#include "latticeskin/gl/texture.h"

namespace latticeskin::gl {

// A GL buffer, texture or vertex array name, deleted with the object.
enum class GlKind { buffer, texture, vertex_array };

template <GlKind kind>
class GlName {
public:
    GlName() = default;
    explicit GlName(const GlFunctions& gl) : gl_(&gl) {
        if constexpr (kind == GlKind::buffer) gl.GenBuffers(1, &id_);
        if constexpr (kind == GlKind::texture) gl.GenTextures(1, &id_);
        if constexpr (kind == GlKind::vertex_array) gl.GenVertexArrays(1, &id_);
    }
    GlName(GlName&& other) noexcept : gl_(other.gl_), id_(std::exchange(other.id_, 0)) {}
    GlName& operator=(GlName&& other) noexcept {
        std::swap(gl_, other.gl_);
        std::swap(id_, other.id_);
        return *this;
    }
    GlName(const GlName&) = delete;
    GlName& operator=(const GlName&) = delete;
    ~GlName() {
        if (id_ == 0) return;
        if constexpr (kind == GlKind::buffer) gl_->DeleteBuffers(1, &id_);
        if constexpr (kind == GlKind::texture) gl_->DeleteTextures(1, &id_);
        if constexpr (kind == GlKind::vertex_array) gl_->DeleteVertexArrays(1, &id_);
    }

    GLuint id() const { return id_; }
    explicit operator bool() const { return id_ != 0; }

private:
    const GlFunctions* gl_ = nullptr;
    GLuint id_ = 0;
};

using GlBuffer = GlName<GlKind::buffer>;
using GlTexture = GlName<GlKind::texture>;
using GlVertexArray = GlName<GlKind::vertex_array>;

// Restores GL_COPY_WRITE_BUFFER, the one binding buffer uploads change, on scope exit.
class CopyWriteBindingGuard {
public:
    explicit CopyWriteBindingGuard(const GlFunctions& gl) : gl_(gl) {
        gl.GetIntegerv(GL_COPY_WRITE_BUFFER_BINDING, &buffer_);
    }
    CopyWriteBindingGuard(const CopyWriteBindingGuard&) = delete;
    CopyWriteBindingGuard& operator=(const CopyWriteBindingGuard&) = delete;
    ~CopyWriteBindingGuard() { gl_.BindBuffer(GL_COPY_WRITE_BUFFER, static_cast<GLuint>(buffer_)); }

private:
    const GlFunctions& gl_;
    GLint buffer_ = 0;
};

// Orphans the buffer's storage and writes `bytes` at its start through GL_COPY_WRITE_BUFFER
// (so no vertex array or other binding changes).
void write_buffer(const GlFunctions& gl, GLuint buffer, std::size_t capacity_bytes,
                  const void* data, std::size_t bytes);

struct MeshBuffers::Impl {
    const GlFunctions* gl = nullptr;
    MeshLayout layout;
    std::uint32_t vertex_count = 0;
    std::uint32_t vertex_capacity = 0;
    std::uint32_t index_count = 0;
    std::uint32_t index_capacity = 0;
    GlVertexArray vertex_array;
    GlBuffer indices;
    std::array<GlBuffer, kAttributeCount> streams;  // by Attribute; empty when not in the layout
    Vector<std::uint32_t> packed_cells;             // upload staging, grown only
    Vector<glm::vec3> lattice_normals;
    std::array<Vector<IndexRange>, kDeformationCount> ranges;
};

// The vertex array of a new mesh: one buffer per stream of its layout, bound to the
// attributes (changes GL_ARRAY_BUFFER and the vertex array: call under a StateGuard).
void set_up_vertex_array(MeshBuffers::Impl& mesh);

struct DeformerBuffers::Impl {
    const GlFunctions* gl = nullptr;
    LatticeShape lattice;
    std::uint32_t joint_capacity = 0;
    std::uint32_t uniform_capacity = 0;  // control points the uniform block declares
    bool has_control_points = false;
    std::uint32_t joint_count = 0;     // joint matrices set
    Vector<glm::vec4> control_points;  // std140 / RGBA32F layout, xyz used
    Vector<float> point_rows;          // the buffer path's rows (12 floats per point)
    Vector<glm::mat4> skinning_matrices;
    // Each storage is uploaded lazily: it holds the data of `uploaded[...]` and is current
    // when that equals `version`.
    std::uint64_t control_point_version = 1;
    std::uint64_t joint_version = 1;
    std::array<std::uint64_t, kFfdPathCount> uploaded{};
    std::uint64_t joints_uploaded = 0;
    GlBuffer uniform_block;
    GlBuffer point_buffer;
    GlTexture point_buffer_texture;
    GlTexture point_texture;
    GlBuffer joint_block;
    GlVertexArray cage_vertex_array;  // no attributes: the cage shader reads the control points
    GlBuffer cage_indices;
    std::uint32_t cage_index_count = 0;
};

// Uploads the control points to `path`'s storage if it is stale and binds it (uniform block
// at `uniform_binding`, textures at `texture_unit`); the joint matrices likewise at
// uniform_binding + 1. Call under a StateGuard.
void bind_control_points(DeformerBuffers::Impl& deformer, FfdPath path, GLuint uniform_binding,
                         GLuint texture_unit);
void bind_skinning_matrices(DeformerBuffers::Impl& deformer, GLuint uniform_binding);
// The cage's vertex array (created on first use): lattice edges as GL_LINES indices.
void bind_cage(DeformerBuffers::Impl& deformer);

struct DeformedVertices::Impl {
    const GlFunctions* gl = nullptr;
    const MeshBuffers::Impl* mesh = nullptr;  // the mesh it was made for
    GlBuffer buffer;                          // 6 floats per vertex slot
    GlVertexArray vertex_array;
    std::uint32_t capacity = 0;  // vertex slots the buffer holds
    // The mesh's streams as buffer textures, for the compute path (made on first use).
    std::array<GlTexture, kAttributeCount> streams;
};

struct InstanceBatch::Impl {
    const GlFunctions* gl = nullptr;
    LatticeShape lattice;
    std::uint32_t joint_count = 0;
    std::uint32_t capacity = 0;
    std::uint32_t count = 0;
    Vector<std::uint16_t> points;   // per instance, per control point: xyz quantised, 0
    Vector<glm::vec4> frames;       // per instance: origin, scale
    Vector<glm::vec4> joints;       // per instance, per joint: the matrix's first 3 rows
    Vector<std::uint8_t> set;       // per instance: set at least once
    std::uint32_t dirty_first = 0;  // instances [dirty_first, dirty_end) to upload
    std::uint32_t dirty_end = 0;
    GlBuffer points_buffer, frames_buffer, joints_buffer;
    GlTexture points_texture, frames_texture, joints_texture;
};

struct Texture2D::Impl {
    GlTexture texture;
    int width = 0;
    int height = 0;
};

namespace detail {

struct Access {
    template <class T>
    static typename T::Impl& impl(T& object) {
        return *object.impl_;
    }
    template <class T>
    static const typename T::Impl& impl(const T& object) {
        return *object.impl_;
    }
    template <class T>
    static T make(UniquePtr<typename T::Impl> impl) {
        return T(std::move(impl));
    }
};

}  // namespace detail

}  // namespace latticeskin::gl
