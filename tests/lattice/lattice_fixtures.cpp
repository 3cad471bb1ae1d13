#include "lattice_fixtures.h"

#include <algorithm>

#include <doctest/doctest.h>

namespace latticeskin::test {

namespace {

void add(latticeskin::Vector<NamedLattice>& out, const char* name, Result<lattice::Lattice> made) {
    INFO(name);
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    out.push_back({name, std::move(made).value()});
}

}  // namespace

latticeskin::Vector<NamedLattice> generator_lattices() {
    latticeskin::Vector<NamedLattice> out;
    add(out, "box",
        offline::make_box_lattice(lattice::Aabb{{-1.0, 0.5, 2.0}, {1.5, 2.0, 3.0}}, {7, 6, 5}));
    add(out, "bent", offline::make_bent_lattice({7, 8, 5}));
    add(out, "bulged", offline::make_bulged_lattice({7, 7, 7}));
    add(out, "twisted", offline::make_twisted_lattice({6, 6, 9}));
    add(out, "star", offline::make_star_lattice({12, 12, 5}));
    add(out, "cylinder",
        offline::make_cylinder_lattice({5, 9, 6}, {{0.5, -1.0, 0.25}, {1.5, 1.0, 1.0}, 0.6, 1.3}));
    add(out, "sphere",
        offline::make_sphere_lattice({5, 10, 8},
                                     {{1.0, 2.0, 3.0}, {0.3, 1.0, -0.2}, 0.8, 1.4, 0.6}));
    return out;
}

lattice::EmbeddingD random_embedding(std::mt19937_64& rng, const lattice::Lattice& lattice,
                                     double margin) {
    std::uniform_real_distribution<double> unit(margin, 1.0 - margin);
    const auto cell = static_cast<std::uint32_t>(rng() % lattice.cell_count());
    return {cell, {unit(rng), unit(rng), unit(rng)}};
}

double stencil_size(const lattice::Lattice& lattice, std::uint32_t cell) {
    const lattice::LatticeDims& dims = lattice.dims();
    const glm::uvec3 c = dims.cell_coords(cell);
    lattice::Aabb box;
    for (std::uint32_t n = 0; n < 4; ++n) {
        for (std::uint32_t m = 0; m < 4; ++m) {
            for (std::uint32_t l = 0; l < 4; ++l) {
                box.extend(lattice.rest_points()[dims.block_point(c, l, m, n)]);
            }
        }
    }
    const glm::dvec3 e = box.extent();
    return std::max({e.x, e.y, e.z}) / 3.0;
}

latticeskin::Vector<glm::dvec3> transformed(const lattice::Lattice& lattice, const glm::dmat3& a,
                                            const glm::dvec3& b) {
    latticeskin::Vector<glm::dvec3> points;
    for (const glm::dvec3& p : lattice.rest_points())
        points.push_back(a * p + b);
    return points;
}

}  // namespace latticeskin::test
