// The refinement's output: triangle slots, added vertex slots and dirty ranges.
//
// Triangle slot t < root count belongs to root t's tree for good (its first triangle), so it
// never moves; the slots after them are handed out and taken back by swapping with the last
// one, and each remembers its owner (node * 4 + slot within the node) so the swap can tell the
// owner where its triangle went. Vertex slots after the mesh's corners come from a free list.
// Every write marks its block of dirty_block_size elements; the ranges are built once per
// update.
#pragma once

#include <cassert>
#include <cstdint>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/refine/refine_instance.h"
#include "latticeskin/refine/refine_vertex.h"

namespace latticeskin::refine::detail {

// A preallocated stack of ids.
struct Stack {
    Vector<std::uint32_t> items;
    std::uint32_t size = 0;

    void reserve(std::size_t capacity) { items.assign(capacity, 0); }
    bool empty() const { return size == 0; }
    void push(std::uint32_t id) {
        assert(size < items.size());
        items[size++] = id;
    }
    std::uint32_t pop() { return items[--size]; }
    std::size_t bytes() const { return items.capacity() * sizeof(std::uint32_t); }
};

// Dirty blocks of one array, one bit each, and the ranges they make.
class DirtyBlocks {
public:
    void allocate(std::uint32_t elements, std::uint32_t unit);
    void mark(std::uint32_t element) {
        const std::uint32_t block = element / dirty_block_size;
        bits_[block / 64] |= std::uint64_t(1) << (block % 64);
    }
    void mark_all(std::uint32_t begin, std::uint32_t end);
    // The ranges of marked blocks below `elements` (in array elements: element * unit), and
    // clears every mark.
    void build(std::uint32_t first_element, std::uint32_t elements);
    std::span<const IndexRange> ranges() const { return {ranges_.data(), range_count_}; }
    std::size_t bytes() const;

private:
    std::uint32_t unit_ = 1;
    Vector<std::uint64_t> bits_;
    Vector<IndexRange> ranges_;
    std::uint32_t range_count_ = 0;
};

class Emitter {
public:
    // base_triangles: the roots' slots; base_vertices: the mesh's corners; uv1, colors: whether
    // added vertices carry those streams (the mesh's corners do).
    void allocate(std::uint32_t base_triangles, std::uint32_t triangle_capacity,
                  std::uint32_t base_vertices, std::uint32_t vertex_capacity, bool uv1,
                  bool colors);
    // Back to the roots' triangles (the caller rewrites them) and no added vertex.
    void reset();
    // Every triangle dirty (for a new user of the output).
    void mark_all_triangles() { triangle_dirty_.mark_all(0, triangle_count_); }

    std::uint32_t base_triangles() const { return base_triangles_; }
    std::uint32_t triangle_count() const { return triangle_count_; }
    std::uint32_t triangle_capacity() const { return triangle_capacity_; }
    std::span<const std::uint32_t> indices() const {
        return {indices_.data(), std::size_t(3) * triangle_count_};
    }
    // Writes triangle `slot`, marking it only when it changes.
    void write(std::uint32_t slot, std::uint32_t a, std::uint32_t b, std::uint32_t c);
    // A new slot after the roots' for `owner` (node * 4 + k); the caller checks capacity.
    std::uint32_t add(std::uint32_t owner);
    // Frees a slot after the roots': the last slot moves into it. Returns the moved slot's owner
    // (none when `slot` was the last), which now lives at `slot`.
    std::uint32_t release(std::uint32_t slot);
    void set_owner(std::uint32_t slot, std::uint32_t owner) {
        owners_[slot - base_triangles_] = owner;
    }

    // Added vertices: ids from base_vertices() on.
    std::uint32_t base_vertices() const { return base_vertices_; }
    std::uint32_t free_vertices() const { return free_vertices_.size; }
    std::uint32_t alloc_vertex(const RefineVertex& vertex, std::uint32_t geo);
    void free_vertex(std::uint32_t v);
    const RefineVertex& added(std::uint32_t v) const { return vertices_[v - base_vertices_]; }
    std::uint32_t added_geo(std::uint32_t v) const { return vertex_geo_[v - base_vertices_]; }
    std::span<const RefineVertex> added_vertices() const {
        return {vertices_.data(), vertex_extent_};
    }
    // The optional streams of added vertices (empty when the mesh has none), set by the caller
    // right after alloc_vertex.
    glm::vec2& added_uv1(std::uint32_t v) { return uv1_[v - base_vertices_]; }
    glm::vec4& added_color(std::uint32_t v) { return colors_[v - base_vertices_]; }
    const glm::vec2& added_uv1(std::uint32_t v) const { return uv1_[v - base_vertices_]; }
    const glm::vec4& added_color(std::uint32_t v) const { return colors_[v - base_vertices_]; }
    std::span<const glm::vec2> added_uv1() const {
        return {uv1_.data(), uv1_.empty() ? 0 : vertex_extent_};
    }
    std::span<const glm::vec4> added_colors() const {
        return {colors_.data(), colors_.empty() ? 0 : vertex_extent_};
    }
    std::uint32_t live_added_vertices() const { return live_vertices_; }

    void build_ranges();
    std::span<const IndexRange> dirty_vertex_ranges() const { return vertex_dirty_.ranges(); }
    std::span<const IndexRange> dirty_index_ranges() const { return triangle_dirty_.ranges(); }
    std::size_t bytes() const;

private:
    std::uint32_t base_triangles_ = 0, triangle_capacity_ = 0, triangle_count_ = 0;
    Vector<std::uint32_t> indices_;
    Vector<std::uint32_t> owners_;  // per slot after the roots'
    std::uint32_t base_vertices_ = 0;
    Vector<RefineVertex> vertices_;     // added vertices
    Vector<std::uint32_t> vertex_geo_;  // per added vertex: its geometric vertex
    Vector<glm::vec2> uv1_;             // per added vertex, or empty
    Vector<glm::vec4> colors_;          // per added vertex, or empty
    Stack free_vertices_;
    std::uint32_t vertex_extent_ = 0;  // added slots ever used
    std::uint32_t live_vertices_ = 0;
    DirtyBlocks vertex_dirty_, triangle_dirty_;
};

}  // namespace latticeskin::refine::detail
