// Deform once, draw in every pass: a mesh's vertices deformed into a vertex buffer once per
// frame (Renderer::deform), which depth, shadow and colour passes then draw like a static mesh
// (the way engines cache GPU skinning). Renderer::deform writes it with a compute shader where
// the context has OpenGL 4.3, with transform feedback otherwise (Renderer::deform_method).
#pragma once

#include <cstdint>
#include <memory>
#include "latticeskin/common/memory.h"

namespace latticeskin::gl {

namespace detail {
struct Access;  // the renderer's way in (src/objects.h)
}

enum class DeformMethod : std::uint8_t {
    compute,             // one compute dispatch per range (GL 4.3)
    transform_feedback,  // one vertex-stage pass per range, rasterizer discarded
};
const char* to_string(DeformMethod method);

// Made by Renderer::create_deformed for one MeshBuffers, and tied to it (destroy it first, with
// the context current). Per vertex slot of the mesh: position xyz then normal xyz, float, in
// the deformation's space (model space), 24 bytes per vertex; its storage grows with the mesh.
// For an engine's own draws: vertex_array() binds position at location 0 and normal at 1 from
// buffer(), the mesh's uv stream at 3 (when it has one) and the mesh's index buffer, so the
// mesh's draw ranges draw it with any program that reads those locations.
class DeformedVertices {
public:
    DeformedVertices(DeformedVertices&&) noexcept;
    DeformedVertices& operator=(DeformedVertices&&) noexcept;
    ~DeformedVertices();

    std::uint32_t buffer() const;
    std::uint32_t vertex_array() const;

    struct Impl;

private:
    friend struct detail::Access;
    explicit DeformedVertices(UniquePtr<Impl> impl);
    UniquePtr<Impl> impl_;
};

}  // namespace latticeskin::gl
