// Lattices and random points the lattice tests share.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>

#include <latticeskin/lattice/lattice.h>
#include <latticeskin/offline/generators.h>

namespace latticeskin::test {

struct NamedLattice {
    std::string name;
    lattice::Lattice lattice;
};

// One lattice of each generator (box, bent, bulged, twisted, star, cylinder, sphere), at
// test-sized resolutions.
latticeskin::Vector<NamedLattice> generator_lattices();

// A cell and (s,t,u) drawn uniformly, (s,t,u) in [margin, 1-margin]^3.
lattice::EmbeddingD random_embedding(std::mt19937_64& rng, const lattice::Lattice& lattice,
                                     double margin = 0.0);

// The cell's size measured independently of Lattice::cell_size: the largest edge of the
// bounding box of its 64 control points, divided by 3 (they span three spacings).
double stencil_size(const lattice::Lattice& lattice, std::uint32_t cell);

// The same control points mapped by x -> a * x + b.
latticeskin::Vector<glm::dvec3> transformed(const lattice::Lattice& lattice, const glm::dmat3& a,
                                            const glm::dvec3& b);

}  // namespace latticeskin::test
