// The shared, immutable side of adaptive refinement (paper §5): a triangle mesh embedded in a
// lattice, with what every instance needs and nobody changes, built once offline
// (latticeskin/offline/refine_mesh_builder.h) or loaded with a bake:
//  - welded topology: corners with equal rest positions are one vertex for adjacency, while
//    normals, UVs and embeddings stay per corner (a UV or normal seam keeps both sides' values;
//    welded corners get one common embedding, so their deformed positions are bitwise equal);
//  - edge adjacency of the input triangles (the roots of the refinement forest);
//  - each root's rest centroid, parameterised in the lattice once (§5.3), and its spread in
//    parameter space, which the per-cell error bound scales with (see refine_instance.h);
//  - each root's state: whether it may be refined at all;
//  - the cell lists: every refinable root belongs to the list of the cell its centroid lies in,
//    or, when its corners reach beyond that cell's neighbours, to the large list; instances
//    decide a list's roots together, with that list's bounds (see refine_instance.h).
// Instances keep a pointer to the mesh and the mesh one to the lattice: the lattice must
// outlive the mesh, and the mesh its instances.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"
#include "latticeskin/refine/refine_vertex.h"

namespace latticeskin::refine {

// Largest mesh we accept (corners, and triangles), so that every index fits the forest's
// 32-bit links with room for its sentinels.
inline constexpr std::size_t max_refine_elements = std::size_t(1) << 28;

// A mesh's corners and triangles, what a RefineMesh is built from. Views: the caller owns them.
struct RefineMeshInput {
    std::span<const glm::vec3> positions;  // per corner, rest, lattice coordinates
    std::span<const glm::vec3> normals;    // per corner
    std::span<const glm::vec2> uvs;        // per corner, or empty (zero UVs)
    // Per corner, or empty: a second uv set (TEXCOORD_1) and vertex colours (COLOR_0, linear
    // RGBA), carried to midpoints like uvs. A mesh without them holds none.
    std::span<const glm::vec2> uv1;
    std::span<const glm::vec4> colors;
    // Per corner, or empty: the build embeds the corners (lattice::embed_points).
    std::span<const lattice::Embedding> embeddings;
    std::span<const std::uint32_t> indices;  // three per triangle
    // Per triangle, or empty (all may be refined). 0 marks a triangle that is never refined
    // (the hook for vertices the skeletal layer skins directly: mark every triangle touching
    // one). Such a triangle stays one triangle, cut only by its neighbours' edge midpoints
    // (§5.1), and its neighbours therefore go at most one level deeper.
    std::span<const std::uint8_t> refinable;
};

// Whether a root triangle may be refined, and if not, why.
enum class RootState : std::uint8_t {
    refinable,
    disabled,      // RefineMeshInput::refinable said so
    outside,       // a corner or the centroid lies outside the lattice (they stay at rest, so
                   // the deformation is not continuous across it and refinement cannot help)
    degenerate,    // zero rest area; with two corners welded it takes no part in adjacency
    non_manifold,  // an edge shared by three or more triangles (every triangle on it)
};
const char* to_string(RootState state);

inline constexpr std::uint32_t no_neighbour = 0xFFFFFFFFu;

// A triangle of the input mesh, the root of one tree of the forest. Edge e runs from
// corners[e] to corners[(e+1)%3].
struct RootTriangle {
    std::array<std::uint32_t, 3> corners{};
    // The triangle across edge e (welded), or no_neighbour: a mesh boundary, a non-manifold
    // edge, or a degenerate triangle's edge.
    std::array<std::uint32_t, 3> neighbours{no_neighbour, no_neighbour, no_neighbour};
    std::array<std::uint8_t, 3> neighbour_edges{};  // that triangle's edge index
    lattice::Embedding centroid;                    // the rest centroid's embedding
    // sum |p_i - p_mean|^2 over the corners' parameters p_i (cell coordinates + (s,t,u)): the
    // triangle's size in parameter space, in cells^2.
    float spread = 0.0f;
    RootState state = RootState::refinable;
    // Refinable roots of a cell list whose corners lie in the list's cell: that cell's own
    // bound holds them (derived from the rest, like list).
    bool within_cell = false;
    std::uint32_t list = 0;  // its cell list (refinable roots only)
};

struct RefineMeshStats {
    std::uint32_t triangles = 0;
    std::uint32_t corners = 0;
    std::uint32_t welded_vertices = 0;
    std::uint32_t interior_edges = 0;      // welded edges with two triangles
    std::uint32_t seam_edges = 0;          // of those, edges whose two sides use other corners
    std::uint32_t boundary_edges = 0;      // welded edges with one triangle
    std::uint32_t non_manifold_edges = 0;  // welded edges with three or more
    std::uint32_t outside_corners = 0;
    std::array<std::uint32_t, 5> roots_by_state{};  // indexed by RootState
};

namespace detail {
struct RefineMeshAccess;
}

class RefineMesh {
public:
    const lattice::Lattice& lattice() const { return *lattice_; }
    std::uint32_t triangle_count() const { return static_cast<std::uint32_t>(roots_.size()); }
    std::uint32_t corner_count() const { return static_cast<std::uint32_t>(corners_.size()); }
    std::uint32_t welded_count() const { return static_cast<std::uint32_t>(welded_rest_.size()); }

    // The input corners as output vertices (welded corners share their embedding).
    std::span<const RefineVertex> corners() const { return corners_; }
    // Per corner, RefineMeshInput::uv1 and colors as given (empty when not).
    std::span<const glm::vec2> corner_uv1() const { return corner_uv1_; }
    std::span<const glm::vec4> corner_colors() const { return corner_colors_; }
    std::span<const RootTriangle> roots() const { return roots_; }
    // Per corner: its welded vertex. Per welded vertex: rest position and embedding.
    std::span<const std::uint32_t> welded_ids() const { return welded_ids_; }
    std::span<const glm::vec3> welded_rest() const { return welded_rest_; }
    std::span<const lattice::Embedding> welded_embeddings() const { return welded_embeddings_; }

    // The length of the rest bounding box's diagonal: thresholds are fractions of it.
    double diagonal() const { return diagonal_; }
    // Whether the rest lattice is an affine image of the regular grid (a box lattice, rotated,
    // scaled or sheared). Only then does the per-cell error bound apply; otherwise instances
    // evaluate the criterion exactly wherever the lattice moved.
    bool rest_affine() const { return rest_affine_; }
    const RefineMeshStats& stats() const { return stats_; }

    // Cell lists: one per cell of the lattice, then the large list.
    std::uint32_t list_count() const { return static_cast<std::uint32_t>(list_spread_.size()); }
    std::uint32_t large_list() const { return list_count() - 1; }
    // The refinable roots of a list, in increasing order.
    std::span<const std::uint32_t> list_roots(std::uint32_t list) const {
        return std::span<const std::uint32_t>(list_roots_)
            .subspan(list_first_[list], list_first_[list + 1] - list_first_[list]);
    }
    // The largest spread of a list's roots.
    float list_spread(std::uint32_t list) const { return list_spread_[list]; }

private:
    friend struct detail::RefineMeshAccess;
    RefineMesh() = default;

    const lattice::Lattice* lattice_ = nullptr;
    Vector<RefineVertex> corners_;
    Vector<glm::vec2> corner_uv1_;
    Vector<glm::vec4> corner_colors_;
    Vector<RootTriangle> roots_;
    Vector<std::uint32_t> welded_ids_;
    Vector<glm::vec3> welded_rest_;
    Vector<lattice::Embedding> welded_embeddings_;
    Vector<std::uint32_t> list_first_;  // list_count() + 1 offsets into list_roots_
    Vector<std::uint32_t> list_roots_;
    Vector<float> list_spread_;
    double diagonal_ = 0.0;
    bool rest_affine_ = false;
    RefineMeshStats stats_;
};

}  // namespace latticeskin::refine
