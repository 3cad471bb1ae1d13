// The per-frame array path of Eq. 1: deform many embedded points with an instance's control
// points. Points are grouped by cell once, offline (CellGroupedEmbeddings), so that each cell's
// 64 control points are broadcast to 8 points at a time and the tensor product is factored
// (Bt*Bu weights, then one sum per l, then Bs), 8 points per vector. Dispatched at run time
// (latticeskin/common/cpu.h): AVX2+FMA where the CPU has it, the build's target otherwise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::lattice {

// A stable order of the points by cell, outside points last. A caller that reorders its vertex
// arrays by it makes FfdDeformJob write its output sequentially.
Vector<std::uint32_t> cell_order(std::span<const Embedding> embeddings);

// Immutable, shared by instances: the embeddings in structure-of-arrays form, one run per
// non-empty cell, each run padded to a multiple of 8 lanes.
class CellGroupedEmbeddings {
public:
    // Validates: rest_positions.size() == embeddings.size() (at most 2^31 points), every
    // inside embedding has cell < dims.cell_count() and finite (s,t,u) in [0,1]^3. Outside
    // points keep their rest position.
    static Result<CellGroupedEmbeddings> create(const LatticeDims& dims,
                                                std::span<const Embedding> embeddings,
                                                std::span<const glm::vec3> rest_positions);

    const LatticeDims& dims() const { return dims_; }
    std::size_t point_count() const { return point_count_; }
    std::size_t outside_count() const { return outside_points_.size(); }
    std::size_t run_count() const { return runs_.size(); }

private:
    friend struct FfdDeformJob;
    struct Run {
        std::uint32_t cell;
        std::uint32_t begin;  // first slot, a multiple of 8
        std::uint32_t count;  // points (slots begin .. begin+count; padding up to a multiple of 8)
    };
    CellGroupedEmbeddings() = default;

    LatticeDims dims_;
    std::size_t point_count_ = 0;
    Vector<Run> runs_;
    Vector<float> s_, t_, u_;        // per slot
    Vector<std::uint32_t> targets_;  // per slot: the point's index in the caller's order
    Vector<std::uint32_t> outside_points_;
    Vector<glm::vec3> outside_rest_;
};

// Eq. 1 over arrays: out[i] = the deformation of point i of `embeddings` by these control
// points, or its rest position when it lies outside the lattice. Inputs are the caller's
// (embeddings: a shared asset's); no allocation, no virtual calls, single thread.
struct FfdDeformJob {
    const CellGroupedEmbeddings* embeddings = nullptr;
    std::span<const glm::vec3> control_points;  // embeddings->dims().point_count()
    std::span<glm::vec3> out;                   // embeddings->point_count()

    // What run() checks, and every control point finite.
    Status validate() const;
    // False, writing nothing, unless embeddings is set and the sizes agree (O(1) checks).
    bool run() const;
};

}  // namespace latticeskin::lattice
