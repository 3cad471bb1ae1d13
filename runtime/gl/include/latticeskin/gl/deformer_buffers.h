// One instance's deformation drivers on the GPU: the lattice's current control points and the
// skin's joint matrices, set each frame and uploaded when a draw needs them.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"

namespace latticeskin::gl {

namespace detail {
struct Access;  // the renderer's way in (src/objects.h)
}

// Control points per axis (each 4..1024); control point (i,j,k) is element i + nx*(j + ny*k)
// and cell (ci,cj,ck), 0 <= ci < nx-3, is ci + (nx-3)*(cj + (ny-3)*ck), as in the lattice layer.
struct LatticeShape {
    int nx = 0;
    int ny = 0;
    int nz = 0;

    std::uint32_t control_point_count() const {
        return static_cast<std::uint32_t>(nx) * static_cast<std::uint32_t>(ny) *
               static_cast<std::uint32_t>(nz);
    }
    std::uint32_t cell_count() const {
        return static_cast<std::uint32_t>(nx - 3) * static_cast<std::uint32_t>(ny - 3) *
               static_cast<std::uint32_t>(nz - 3);
    }
    bool operator==(const LatticeShape&) const = default;
};

// Made by Renderer::create_deformer; owns GL objects, so destroy it with its context current
// and before the Renderer.
class DeformerBuffers {
public:
    DeformerBuffers(DeformerBuffers&&) noexcept;
    DeformerBuffers& operator=(DeformerBuffers&&) noexcept;
    ~DeformerBuffers();

    // Copies the current control points (exactly lattice().control_point_count(), finite).
    // They reach the GPU at the next draw or readback, in the storage its FFD path reads
    // (uniform block, 3-D texture or buffer texture), so switching paths needs no re-set.
    Status set_control_points(std::span<const glm::vec3> control_points);

    // Copies the joint matrices (model space, inverse bind applied; at most joint_capacity(),
    // finite); skin joint indices refer to this array.
    Status set_skinning_matrices(std::span<const glm::mat4> skinning_matrices);

    const LatticeShape& lattice() const;
    std::uint32_t joint_capacity() const;

    struct Impl;

private:
    friend struct detail::Access;
    explicit DeformerBuffers(UniquePtr<Impl> impl);
    UniquePtr<Impl> impl_;
};

}  // namespace latticeskin::gl
