#include "triangle_partition.h"

#include <algorithm>

namespace latticeskin::gl {

void TrianglePartition::reset(std::uint32_t capacity) {
    slot_of_.assign(capacity, kNone);
    kind_of_.assign(capacity, 0);
    triangle_at_.assign(capacity, kNone);
    begin_.fill(0);
    dirty_.assign(capacity, 0);
    dirty_slots_.clear();
    dirty_slots_.reserve(capacity);
}

void TrianglePartition::mark(std::uint32_t slot) {
    if (dirty_[slot] != 0) return;
    dirty_[slot] = 1;
    dirty_slots_.push_back(slot);
}

void TrianglePartition::place(std::uint32_t t, std::uint32_t slot) {
    triangle_at_[slot] = t;
    slot_of_[t] = slot;
    mark(slot);
}

void TrianglePartition::insert(std::uint32_t t, std::uint8_t kind) {
    // The new slot opens past the last region; each region after `kind` moves its first
    // triangle there, which opens a slot just past the region before it.
    std::uint32_t hole = begin_[kKinds]++;
    for (int r = kKinds - 1; r > kind; --r) {
        if (begin_[r] != hole) place(triangle_at_[begin_[r]], hole);
        hole = begin_[r]++;
    }
    kind_of_[t] = kind;
    place(t, hole);
}

void TrianglePartition::remove(std::uint32_t t) {
    // The region's last triangle fills t's slot; each later region then moves its last
    // triangle into the slot that opened just before it.
    const std::uint8_t kind = kind_of_[t];
    const std::uint32_t slot = slot_of_[t];
    std::uint32_t hole = begin_[kind + 1] - 1;
    if (slot != hole) place(triangle_at_[hole], slot);
    for (int r = kind + 1; r < kKinds; ++r) {
        const std::uint32_t last = begin_[r + 1] - 1;
        --begin_[r];
        if (last != hole && begin_[r] <= last) place(triangle_at_[last], hole);
        hole = begin_[r + 1] - 1;
    }
    --begin_[kKinds];
    slot_of_[t] = kNone;
    triangle_at_[begin_[kKinds]] = kNone;
}

void TrianglePartition::update(std::uint32_t t, std::uint8_t kind) {
    if (kind_of_[t] == kind) {
        mark(slot_of_[t]);
        return;
    }
    remove(t);
    insert(t, kind);
}

std::span<const std::uint32_t> TrianglePartition::dirty_slots() {
    std::sort(dirty_slots_.begin(), dirty_slots_.end());
    // Slots past the count (freed by removals) hold nothing to upload.
    const auto end = std::lower_bound(dirty_slots_.begin(), dirty_slots_.end(), count());
    return {dirty_slots_.data(), static_cast<std::size_t>(end - dirty_slots_.begin())};
}

void TrianglePartition::clear_dirty() {
    for (const std::uint32_t slot : dirty_slots_)
        dirty_[slot] = 0;
    dirty_slots_.clear();
}

}  // namespace latticeskin::gl
