// Instances of one asset that do not refine (far level of detail), drawn in one instanced call
// per program (Renderer::draw_instances, or an engine's own programs on the contract's packed
// variant and InstanceBatch binding through Renderer::bind_batch).
//
// What an instance uploads per frame (upload_bytes_per_instance()): its control points
// quantised to 16 bits per coordinate within their own bounds (8 bytes a point: GL_RGBA16,
// w unused), its frame (origin and scale, 32 bytes) and its joint matrices as 3x4 rows
// (48 bytes a joint), half of what float control points and 4x4 matrices take. Quantising
// rounds to the nearest of 65536 steps across the instance's control-point bounds, so every
// decoded control point, and hence (Eq. 1 being a convex combination) every deformed
// lattice position, lies within error_bound() of the unquantised one per axis (plus fp32
// rounding). Joint matrices are uploaded unquantised. See shaders/ffd_packed.glsl and
// skin_packed.glsl for the layouts.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/gl/deformer_buffers.h"

namespace latticeskin::gl {

namespace detail {
struct Access;  // the renderer's way in (src/objects.h)
}

// Made by Renderer::create_batch; owns GL objects, so destroy it with its context current and
// before the Renderer. Setting copies into staging memory allocated at creation; the instances
// set since the last upload reach the GPU at the next bind or draw.
class InstanceBatch {
public:
    InstanceBatch(InstanceBatch&&) noexcept;
    InstanceBatch& operator=(InstanceBatch&&) noexcept;
    ~InstanceBatch();

    // Instance `instance` (below capacity()): its control points (lattice().control_point_count(),
    // finite, model or world space as the caller draws them) and its skinning matrices (exactly
    // joint_count(), finite, affine).
    Status set_instance(std::uint32_t instance, std::span<const glm::vec3> control_points,
                        std::span<const glm::mat4> skinning_matrices);
    // How many instances a draw draws: [0, count), each set at least once.
    Status set_count(std::uint32_t count);

    std::uint32_t count() const;
    std::uint32_t capacity() const;
    const LatticeShape& lattice() const;
    std::uint32_t joint_count() const;
    std::uint32_t upload_bytes_per_instance() const;
    // Per axis, the largest distance between instance `instance`'s decoded control points and
    // those given to set_instance: its bounds' extent / 131070.
    glm::vec3 error_bound(std::uint32_t instance) const;

    struct Impl;

private:
    friend struct detail::Access;
    explicit InstanceBatch(UniquePtr<Impl> impl);
    UniquePtr<Impl> impl_;
};

}  // namespace latticeskin::gl
