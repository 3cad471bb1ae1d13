#include "emitter.h"
#include "latticeskin/common/memory.h"

#include <algorithm>

namespace latticeskin::refine::detail {

namespace {

constexpr std::uint32_t none = 0xFFFFFFFFu;

template <class T>
std::size_t bytes_of(const Vector<T>& v) {
    return v.capacity() * sizeof(T);
}

}  // namespace

void DirtyBlocks::allocate(std::uint32_t elements, std::uint32_t unit) {
    unit_ = unit;
    const std::uint32_t blocks = (elements + dirty_block_size - 1) / dirty_block_size;
    bits_.assign(blocks / 64 + 1, 0);
    ranges_.resize(blocks / 2 + 2);  // marked blocks merge with marked neighbours
    range_count_ = 0;
}

void DirtyBlocks::mark_all(std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t e = begin; e < end; e += dirty_block_size)
        mark(e);
    if (end > begin) mark(end - 1);
}

void DirtyBlocks::build(std::uint32_t first_element, std::uint32_t elements) {
    range_count_ = 0;
    const std::uint32_t blocks = (elements + dirty_block_size - 1) / dirty_block_size;
    for (std::uint32_t b = 0; b < blocks; ++b) {
        if (!(bits_[b / 64] >> (b % 64) & 1)) continue;
        const std::uint32_t begin = (first_element + b * dirty_block_size) * unit_;
        const std::uint32_t end =
            (first_element + std::min((b + 1) * dirty_block_size, elements)) * unit_;
        if (range_count_ > 0 && ranges_[range_count_ - 1].end == begin) {
            ranges_[range_count_ - 1].end = end;
        } else {
            ranges_[range_count_++] = {begin, end};
        }
    }
    std::fill(bits_.begin(), bits_.end(), 0);
}

std::size_t DirtyBlocks::bytes() const {
    return bytes_of(bits_) + bytes_of(ranges_);
}

void Emitter::allocate(std::uint32_t base_triangles, std::uint32_t triangle_capacity,
                       std::uint32_t base_vertices, std::uint32_t vertex_capacity, bool uv1,
                       bool colors) {
    base_triangles_ = base_triangles;
    triangle_capacity_ = triangle_capacity;
    indices_.assign(std::size_t(3) * triangle_capacity, 0);
    owners_.assign(triangle_capacity - base_triangles, none);
    base_vertices_ = base_vertices;
    vertices_.resize(vertex_capacity);
    vertex_geo_.resize(vertex_capacity);
    uv1_.resize(uv1 ? vertex_capacity : 0);
    colors_.resize(colors ? vertex_capacity : 0);
    free_vertices_.reserve(vertex_capacity);
    triangle_dirty_.allocate(triangle_capacity, 3);
    vertex_dirty_.allocate(vertex_capacity, 1);
    reset();
}

void Emitter::reset() {
    triangle_count_ = base_triangles_;
    free_vertices_.size = 0;
    const std::uint32_t capacity = static_cast<std::uint32_t>(vertices_.size());
    for (std::uint32_t v = capacity; v-- > 0;)
        free_vertices_.push(base_vertices_ + v);
    // Freed slots below the extent keep their data, and a renderer's copy of them is still
    // valid: only the roots' triangles are rewritten (and marked) by the caller.
    live_vertices_ = 0;
    triangle_dirty_.mark_all(0, base_triangles_);
}

void Emitter::write(std::uint32_t slot, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    std::uint32_t* const out = &indices_[3 * std::size_t(slot)];
    if (out[0] == a && out[1] == b && out[2] == c) return;
    out[0] = a, out[1] = b, out[2] = c;
    triangle_dirty_.mark(slot);
}

std::uint32_t Emitter::add(std::uint32_t owner) {
    assert(triangle_count_ < triangle_capacity_);
    const std::uint32_t slot = triangle_count_++;
    owners_[slot - base_triangles_] = owner;
    indices_[3 * std::size_t(slot)] = none;  // forces the first write to mark it
    return slot;
}

std::uint32_t Emitter::release(std::uint32_t slot) {
    assert(slot >= base_triangles_ && slot < triangle_count_);
    const std::uint32_t last = --triangle_count_;
    if (slot == last) return none;
    const std::uint32_t owner = owners_[last - base_triangles_];
    std::copy_n(&indices_[3 * std::size_t(last)], 3, &indices_[3 * std::size_t(slot)]);
    owners_[slot - base_triangles_] = owner;
    triangle_dirty_.mark(slot);
    return owner;
}

std::uint32_t Emitter::alloc_vertex(const RefineVertex& vertex, std::uint32_t geo) {
    const std::uint32_t v = free_vertices_.pop();
    const std::uint32_t slot = v - base_vertices_;
    vertices_[slot] = vertex;
    vertex_geo_[slot] = geo;
    vertex_extent_ = std::max(vertex_extent_, slot + 1);
    ++live_vertices_;
    vertex_dirty_.mark(slot);
    return v;
}

void Emitter::free_vertex(std::uint32_t v) {
    free_vertices_.push(v);
    --live_vertices_;
}

void Emitter::build_ranges() {
    vertex_dirty_.build(base_vertices_, vertex_extent_);
    triangle_dirty_.build(0, triangle_count_);
}

std::size_t Emitter::bytes() const {
    return bytes_of(indices_) + bytes_of(owners_) + bytes_of(vertices_) + bytes_of(vertex_geo_) +
           bytes_of(uv1_) + bytes_of(colors_) + free_vertices_.bytes() + vertex_dirty_.bytes() +
           triangle_dirty_.bytes();
}

}  // namespace latticeskin::refine::detail
