// Triangles grouped by the program that draws them, so that a mesh's index buffer holds each
// kind as one contiguous range (one draw per program) while triangles come, go and change
// kind frame by frame (refinement). The index buffer's triangle slots [0, count) are split into
// regions [begin(k), begin(k + 1)) per kind k; a change costs at most one move per region
// (swapping the moved triangle with a region's end), and the slots it rewrote are recorded so
// only they are uploaded.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include "latticeskin/common/memory.h"

namespace latticeskin::gl {

class TrianglePartition {
public:
    static constexpr int kKinds = 3;

    // Room for `capacity` triangles (allocates once), all slots empty.
    void reset(std::uint32_t capacity);

    // Triangle t (an id below the capacity, not present) joins kind k.
    void insert(std::uint32_t t, std::uint8_t kind);
    // Triangle t (present) leaves.
    void remove(std::uint32_t t);
    // Triangle t (present) now has kind k, and its indices changed: its slot is rewritten.
    void update(std::uint32_t t, std::uint8_t kind);

    bool present(std::uint32_t t) const { return slot_of_[t] != kNone; }
    std::uint8_t kind(std::uint32_t t) const { return kind_of_[t]; }
    std::uint32_t count() const { return begin_[kKinds]; }
    std::uint32_t begin(int kind) const { return begin_[kind]; }
    std::uint32_t triangle_at(std::uint32_t slot) const { return triangle_at_[slot]; }

    // Slots rewritten since the last clear_dirty(), in increasing order (sorts in place).
    std::span<const std::uint32_t> dirty_slots();
    void clear_dirty();

private:
    static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
    void place(std::uint32_t t, std::uint32_t slot);
    void mark(std::uint32_t slot);

    Vector<std::uint32_t> slot_of_;      // per triangle id
    Vector<std::uint8_t> kind_of_;       // per triangle id
    Vector<std::uint32_t> triangle_at_;  // per slot
    std::array<std::uint32_t, kKinds + 1> begin_{};
    Vector<std::uint8_t> dirty_;  // per slot
    Vector<std::uint32_t> dirty_slots_;
};

}  // namespace latticeskin::gl
