// Independent checks of refined output, and deformations, the refine tests share.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include <latticeskin/lattice/lattice.h>
#include <latticeskin/refine/refine_instance.h>
#include <latticeskin/scenarios/shapes.h>

namespace latticeskin::test {

// Topology of an indexed triangle set, with vertices welded by bitwise-equal rest position.
struct Topology {
    std::size_t triangles = 0;
    std::size_t vertices = 0;           // welded vertices the triangles use
    std::size_t edges = 0;              // welded undirected edges
    std::size_t edges_not_two = 0;      // edges without exactly two triangles
    std::size_t repeated_directed = 0;  // directed edges used by two triangles (orientation)
    std::size_t t_junctions = 0;        // (vertex, edge) pairs: vertex strictly inside the edge
    std::size_t degenerate = 0;         // triangles with two welded corners equal
    double area = 0.0;                  // total rest area
    // Edges with exactly one triangle, by their ends' rest positions.
    std::vector<std::array<glm::vec3, 2>> boundary;
    // V - E + F of the welded surface.
    long euler() const { return long(vertices) - long(edges) + long(triangles); }
};
Topology check_topology(std::span<const refine::RefineVertex> vertices,
                        std::span<const std::uint32_t> indices);

// Every output vertex of an instance, the mesh's corners and the added ones, in index order.
std::vector<refine::RefineVertex> output_vertices(const refine::RefineInstance& instance);

// In the z = 0 plane, a fan of four triangles a b c, b d c, d e c, e a c about c = (0.5,0.5),
// a = (0,0), b = (1,0), d = (1,1), e = (0,1), and: 4, a triangle a a' b with a' at a's position;
// 5, e h d with h = (0.5,1) (three distinct collinear corners); 6 and 8, fins a b f and b a g
// above and below the plane (edge ab then has three triangles); 7, b x d with x = (3,0.5)
// (outside a lattice over [-0.5,1.5]^3).
scenarios::TriangleMesh mixed_mesh();

// Rest area of a triangle mesh.
double rest_area(const scenarios::TriangleMesh& mesh);

std::vector<glm::vec3> rest_points(const lattice::Lattice& lattice);

// rest + a sum of three random sinusoids of the rest position: a smooth field with amplitude
// `amplitude` times the control points' diagonal and about one wave over the lattice.
std::vector<glm::vec3> random_smooth_deformation(std::mt19937_64& rng,
                                                 const lattice::Lattice& lattice, double amplitude);

// A box lattice fitted to the mesh and the refine mesh on it. On the heap and never moved: the
// refine mesh points to the lattice.
struct Rig {
    lattice::Lattice lattice;
    std::optional<refine::RefineMesh> mesh;
};
std::unique_ptr<Rig> make_rig(const scenarios::TriangleMesh& mesh, const lattice::LatticeDims& dims,
                              double padding = 0.05);

}  // namespace latticeskin::test
