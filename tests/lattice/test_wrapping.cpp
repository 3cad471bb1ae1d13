// Wrapping lattices (§4.1: cylinders and spheres): the generators against the analytic shapes,
// Eq. 1 across the periodic seam against the same lattice unrolled (its first three layers
// repeated past the seam), continuity of position, Jacobian and normal across the seam, embedding
// round trips over the whole shell and the seam, and version-2 lattice files (version 1 still
// loads).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <latticeskin/common/binary_file.h>
#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/lattice/lattice_file.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/offline/lattice_builder.h>

#include "lattice_fixtures.h"

using namespace latticeskin;

namespace {

constexpr double pi = 3.14159265358979323846;

const offline::CylinderShape tilted_cylinder{{0.2, -0.3, 0.1}, {1.2, 0.4, 2.0}, 0.6, 1.2};
const offline::SphereShape tilted_sphere{{1.0, 2.0, 3.0}, {0.3, 1.0, -0.2}, 0.8, 1.4, 0.6};

lattice::Lattice cylinder(const lattice::LatticeDims& dims,
                          const offline::CylinderShape& shape = tilted_cylinder,
                          const offline::LttOptions& ltt = {}) {
    Result<lattice::Lattice> made = offline::make_cylinder_lattice(dims, shape, ltt);
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    return std::move(made).value();
}

lattice::Lattice sphere(const lattice::LatticeDims& dims,
                        const offline::SphereShape& shape = tilted_sphere) {
    Result<lattice::Lattice> made = offline::make_sphere_lattice(dims, shape);
    REQUIRE_MESSAGE(made.ok(), made.status().message());
    return std::move(made).value();
}

// An orthonormal frame (first, second, axis) around a unit axis, any first.
struct Frame {
    glm::dvec3 first, second, axis;
};
Frame frame_around(const glm::dvec3& direction) {
    Frame f;
    f.axis = glm::normalize(direction);
    const glm::dvec3 w = std::abs(f.axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    f.first = glm::normalize(w - glm::dot(w, f.axis) * f.axis);
    f.second = glm::cross(f.axis, f.first);
    return f;
}

// Angle of the component of v perpendicular to the frame's axis, in (-pi, pi].
double angle_in(const Frame& f, const glm::dvec3& v) {
    return std::atan2(glm::dot(v, f.second), glm::dot(v, f.first));
}

double wrapped(double angle) {
    return angle - 2.0 * pi * std::round(angle / (2.0 * pi));
}

// The rest control points moved by a smooth field plus a random jitter, as an instance's would
// be (the seam must hold for any control points, not only the symmetric rest ones).
latticeskin::Vector<glm::dvec3> deformed_points(const lattice::Lattice& lattice,
                                                std::mt19937_64& rng) {
    std::normal_distribution<double> jitter(0.0, 0.05);
    const lattice::Aabb& box = lattice.control_bounds();
    const double size = glm::length(box.extent());
    latticeskin::Vector<glm::dvec3> points;
    for (const glm::dvec3& p : lattice.rest_points()) {
        const glm::dvec3 q = (p - box.min) / size;
        const glm::dvec3 wave(std::sin(3.0 * q.y + 1.0), std::cos(2.0 * q.z), std::sin(2.5 * q.x));
        points.push_back(p + 0.1 * size * wave +
                         size * glm::dvec3(jitter(rng), jitter(rng), jitter(rng)) * 0.1);
    }
    return points;
}

// The deformed normal of a rest normal n at an embedding: cof(J) J0^T n, normalised (J0, J the
// rest and deformed Jacobians d x / d(s,t,u)), i.e. (J J0^-1)^-T n up to a positive factor.
glm::dvec3 deformed_normal(const glm::dmat3& rest_jacobian, const glm::dmat3& jacobian,
                           const glm::dvec3& n) {
    return glm::normalize(glm::inverse(glm::transpose(jacobian)) *
                          (glm::transpose(rest_jacobian) * n));
}

double max_abs(const glm::dvec3& d) {
    return std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
}

}  // namespace

TEST_CASE("cylinder: knots on the analytic tube, the ripple between them within the stated bound") {
    for (const std::uint32_t ny : {6u, 12u}) {
        const lattice::LatticeDims dims{5, ny, 6};
        const lattice::Lattice lattice = cylinder(dims);
        CAPTURE(ny);
        CHECK(lattice.dims().periodic == 2);
        CHECK(lattice.cell_count() == 2 * ny * 3);
        CHECK(lattice.orientation() == 1);
        const offline::CylinderShape& shape = tilted_cylinder;
        const Frame f = frame_around(shape.top - shape.base);
        const double height = glm::length(shape.top - shape.base);
        const double radial = (shape.outer_radius - shape.inner_radius) / 2.0;
        const double ripple_bound = 6.0 / std::pow(double(ny), 4.0);  // generators.h
        double worst_knot = 0.0, worst_height = 0.0, worst_angle = 0.0, deepest = 0.0;
        double highest = 0.0;
        glm::dvec3 angle_zero(0.0);
        for (std::uint32_t cell = 0; cell < lattice.cell_count(); ++cell) {
            const glm::uvec3 c = lattice.dims().cell_coords(cell);
            for (int a = 0; a <= 4; ++a) {
                for (int b = 0; b <= 8; ++b) {
                    for (int g = 0; g <= 4; ++g) {
                        const glm::dvec3 stu(a / 4.0, b / 8.0, g / 4.0);
                        const glm::dvec3 q = lattice::evaluate_ffd(
                            lattice.dims(), lattice.rest_points(), lattice::EmbeddingD{cell, stu});
                        const glm::dvec3 d = q - shape.base;
                        const double along = glm::dot(d, f.axis);
                        const glm::dvec3 across = d - along * f.axis;
                        const double r = shape.inner_radius + (c.x + stu.x) * radial;
                        worst_height =
                            std::max(worst_height, std::abs(along - (c.z + stu.z) * height / 3.0));
                        const double relative = glm::length(across) / r;
                        highest = std::max(highest, relative - 1.0);
                        if (b == 0 || b == 8) {
                            worst_knot = std::max(worst_knot, std::abs(relative - 1.0));
                            if (cell == 0 && b == 0) angle_zero = across;
                            const double expected = (c.y + stu.y) * 2.0 * pi / ny;
                            const double got = angle_in(f, across) - angle_in(f, angle_zero);
                            if (glm::length(angle_zero) > 0.0) {
                                worst_angle =
                                    std::max(worst_angle, std::abs(wrapped(got - expected)));
                            }
                        } else {
                            deepest = std::max(deepest, 1.0 - relative);
                        }
                    }
                }
            }
        }
        CHECK(worst_knot < 1e-12);
        CHECK(worst_height < 1e-12);
        CHECK(worst_angle < 1e-12);
        CHECK(highest < 1e-12);
        CHECK(deepest > 0.0);
        CHECK(deepest < ripple_bound);
    }
}

TEST_CASE("sphere: knots of both angles on the analytic shell, the caps left out") {
    const lattice::Lattice lattice = sphere({5, 10, 8});
    const offline::SphereShape& shape = tilted_sphere;
    const Frame f = frame_around(shape.polar_axis);
    const double latitude_spacing = (pi - 2.0 * shape.polar_cap) / 5.0;
    const double radial = (shape.outer_radius - shape.inner_radius) / 2.0;
    double worst_radius = 0.0, worst_latitude = 0.0, highest_latitude = 0.0;
    for (std::uint32_t cell = 0; cell < lattice.cell_count(); ++cell) {
        const glm::uvec3 c = lattice.dims().cell_coords(cell);
        for (int a = 0; a <= 4; ++a) {
            for (int b = 0; b <= 1; ++b) {
                for (int g = 0; g <= 1; ++g) {
                    const glm::dvec3 stu(a / 4.0, b, g);
                    const glm::dvec3 q = lattice::evaluate_ffd(
                        lattice.dims(), lattice.rest_points(), lattice::EmbeddingD{cell, stu});
                    const glm::dvec3 d = q - shape.center;
                    const double r = shape.inner_radius + (c.x + stu.x) * radial;
                    worst_radius = std::max(worst_radius, std::abs(glm::length(d) / r - 1.0));
                    const double latitude = std::asin(glm::dot(d, f.axis) / glm::length(d));
                    const double expected =
                        -0.5 * pi + shape.polar_cap + (c.z + stu.z) * latitude_spacing;
                    worst_latitude = std::max(worst_latitude, std::abs(latitude - expected));
                }
            }
        }
        // The whole region, knots or not, stays out of the caps but for the ripple.
        for (int k = 0; k < 27; ++k) {
            const glm::dvec3 stu(k % 3 * 0.5, k / 3 % 3 * 0.5, k / 9 * 0.5);
            const glm::dvec3 d = lattice::evaluate_ffd(lattice.dims(), lattice.rest_points(),
                                                       lattice::EmbeddingD{cell, stu}) -
                                 shape.center;
            highest_latitude = std::max(highest_latitude,
                                        std::abs(std::asin(glm::dot(d, f.axis) / glm::length(d))));
        }
    }
    CHECK(worst_radius < 1e-12);
    CHECK(worst_latitude < 1e-12);
    CHECK(highest_latitude < 0.5 * pi - shape.polar_cap + 1e-3);
}

TEST_CASE("wrapping generators refuse what would fold, and periodic axes are validated") {
    // The ring one spacing inside the inner radius would reach the axis.
    const Result<lattice::Lattice> thick =
        offline::make_cylinder_lattice({4, 8, 4}, {{0, 0, 0}, {0, 0, 1}, 0.5, 1.0});
    REQUIRE_FALSE(thick.ok());
    CHECK(thick.status().message().find("would reach the axis") != std::string::npos);
    // Latitudes one spacing beyond a cap of 0.1 rad would cross the pole.
    const Result<lattice::Lattice> narrow_cap =
        offline::make_sphere_lattice({5, 8, 6}, {{0, 0, 0}, {0, 0, 1}, 0.8, 1.2, 0.1});
    REQUIRE_FALSE(narrow_cap.ok());
    CHECK(narrow_cap.status().message().find("cross a pole") != std::string::npos);
    // Only the angle wraps.
    lattice::LatticeDims x_periodic{5, 8, 5};
    x_periodic.periodic = 1;
    const Result<lattice::Lattice> wrong_axis = offline::make_cylinder_lattice(x_periodic);
    REQUIRE_FALSE(wrong_axis.ok());
    CHECK(wrong_axis.status().message() ==
          "cylinder lattice 5x8x5: only the angle axis (y) wraps, not periodic 0x1");
    // The box and the morphing generators make no periodic axis.
    CHECK_FALSE(offline::make_box_lattice(lattice::Aabb{{0, 0, 0}, {1, 1, 1}}, x_periodic).ok());
    CHECK_FALSE(offline::make_twisted_lattice(x_periodic).ok());
    lattice::LatticeDims beyond{4, 4, 4};
    beyond.periodic = 8;
    const Status status = lattice::validate_dims(beyond);
    CHECK(status.message() == "lattice 4x4x4: periodic axes 0x8 name an axis beyond z");
    // A box's points declared periodic fold where the last layer meets the first.
    const Result<lattice::Lattice> box =
        offline::make_box_lattice(lattice::Aabb{{0, 0, 0}, {1, 1, 1}}, {5, 6, 5});
    REQUIRE(box.ok());
    lattice::LatticeDims wrapped_box = box->dims();
    wrapped_box.periodic = 2;
    const Result<lattice::Lattice> folded = offline::build_lattice(
        wrapped_box,
        latticeskin::Vector<glm::dvec3>(box->rest_points().begin(), box->rest_points().end()));
    REQUIRE_FALSE(folded.ok());
    CHECK(folded.status().message().find("folds") != std::string::npos);
}

TEST_CASE("Eq. 1 across the seam is the unrolled lattice's, for deformed control points") {
    std::mt19937_64 rng(41);
    for (const test::NamedLattice& entry : {test::NamedLattice{"cylinder", cylinder({5, 8, 6})},
                                            test::NamedLattice{"sphere", sphere({5, 10, 8})}}) {
        INFO(entry.name);
        const lattice::Lattice& lattice = entry.lattice;
        const lattice::LatticeDims& dims = lattice.dims();
        const latticeskin::Vector<glm::dvec3> points = deformed_points(lattice, rng);
        // The unrolled lattice repeats layers 0, 1, 2 of y after the last and does not wrap: its
        // cells along y are the periodic one's, in the same order, with plain indices.
        const lattice::LatticeDims unrolled{dims.nx, dims.ny + 3, dims.nz};
        latticeskin::Vector<glm::dvec3> unrolled_points(unrolled.point_count());
        for (std::uint32_t k = 0; k < unrolled.nz; ++k) {
            for (std::uint32_t j = 0; j < unrolled.ny; ++j) {
                for (std::uint32_t i = 0; i < unrolled.nx; ++i) {
                    unrolled_points[unrolled.point_index(i, j, k)] =
                        points[dims.point_index(i, j % dims.ny, k)];
                }
            }
        }
        REQUIRE(unrolled.cells() == dims.cells());
        double worst = 0.0, worst_jacobian = 0.0;
        latticeskin::Vector<lattice::Embedding> embeddings;
        latticeskin::Vector<glm::vec3> rest;
        for (int n = 0; n < 4000; ++n) {
            const lattice::EmbeddingD e = test::random_embedding(rng, lattice);
            glm::dmat3 j_periodic, j_unrolled;
            const glm::dvec3 a = lattice::evaluate_ffd_jacobian(dims, points, e, j_periodic);
            const glm::dvec3 b =
                lattice::evaluate_ffd_jacobian(unrolled, unrolled_points, e, j_unrolled);
            worst = std::max(worst, max_abs(a - b));
            for (int c = 0; c < 3; ++c)
                worst_jacobian = std::max(worst_jacobian, max_abs(j_periodic[c] - j_unrolled[c]));
            embeddings.push_back(lattice::to_float(e));
            rest.push_back(glm::vec3(a));
        }
        CHECK(worst < 1e-12);
        CHECK(worst_jacobian < 1e-12);

        // The array path gathers blocks across the seam: the same as the unrolled lattice's
        // contiguous blocks.
        const latticeskin::Vector<glm::vec3> float_points(points.begin(), points.end());
        const latticeskin::Vector<glm::vec3> float_unrolled(unrolled_points.begin(),
                                                            unrolled_points.end());
        Result<lattice::CellGroupedEmbeddings> periodic_groups =
            lattice::CellGroupedEmbeddings::create(dims, embeddings, rest);
        Result<lattice::CellGroupedEmbeddings> unrolled_groups =
            lattice::CellGroupedEmbeddings::create(unrolled, embeddings, rest);
        REQUIRE(periodic_groups.ok());
        REQUIRE(unrolled_groups.ok());
        latticeskin::Vector<glm::vec3> out_periodic(rest.size()), out_unrolled(rest.size());
        REQUIRE(lattice::FfdDeformJob{&*periodic_groups, float_points, out_periodic}.run());
        REQUIRE(lattice::FfdDeformJob{&*unrolled_groups, float_unrolled, out_unrolled}.run());
        CHECK(std::memcmp(out_periodic.data(), out_unrolled.data(),
                          out_periodic.size() * sizeof(glm::vec3)) == 0);
    }
}

TEST_CASE("no jump across the seam: both sides give one position, Jacobian and normal") {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (const test::NamedLattice& entry : {test::NamedLattice{"cylinder", cylinder({5, 8, 6})},
                                            test::NamedLattice{"sphere", sphere({5, 10, 8})}}) {
        INFO(entry.name);
        const lattice::Lattice& lattice = entry.lattice;
        const lattice::LatticeDims& dims = lattice.dims();
        const glm::uvec3 cells = dims.cells();
        const latticeskin::Vector<glm::dvec3> points = deformed_points(lattice, rng);
        double worst_position = 0.0, worst_jacobian = 0.0, worst_normal = 0.0;
        double near_position = 0.0, near_normal = 0.0, far_side = 0.0;
        int embedded_on_seam = 0, near_pairs = 0, crossed = 0;
        for (std::uint32_t ck = 0; ck < cells.z; ++ck) {
            for (std::uint32_t ci = 0; ci < cells.x; ++ci) {
                const std::uint32_t last = dims.cell_index({ci, cells.y - 1, ck});
                const std::uint32_t first = dims.cell_index({ci, 0, ck});
                const double size = lattice.cell_size(first);
                for (int n = 0; n < 20; ++n) {
                    const double s = unit(rng), u = unit(rng);
                    const lattice::EmbeddingD before{last, {s, 1.0, u}}, after{first, {s, 0.0, u}};
                    glm::dmat3 jb, ja, rest_b, rest_a;
                    const glm::dvec3 qb = lattice::evaluate_ffd_jacobian(dims, points, before, jb);
                    const glm::dvec3 qa = lattice::evaluate_ffd_jacobian(dims, points, after, ja);
                    const glm::dvec3 xb =
                        lattice::evaluate_ffd_jacobian(dims, lattice.rest_points(), before, rest_b);
                    lattice::evaluate_ffd_jacobian(dims, lattice.rest_points(), after, rest_a);
                    worst_position = std::max(worst_position, glm::length(qb - qa) / size);
                    for (int c = 0; c < 3; ++c)
                        worst_jacobian =
                            std::max(worst_jacobian, glm::length(jb[c] - ja[c]) / size);
                    const glm::dvec3 normal = glm::normalize(
                        glm::dvec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5));
                    worst_normal =
                        std::max(worst_normal, glm::length(deformed_normal(rest_b, jb, normal) -
                                                           deformed_normal(rest_a, ja, normal)));

                    // The seam's rest point embeds (in one of its two cells) and deforms to the
                    // same place from there.
                    const lattice::EmbedResult on = lattice::embed_point(lattice, xb);
                    if (on.outcome == lattice::EmbedOutcome::inside) {
                        ++embedded_on_seam;
                        far_side = std::max(
                            far_side,
                            glm::length(lattice::evaluate_ffd(dims, points, on.embedding) - qb) /
                                size);
                    }

                    // Rest points 1e-7 of a cell to either side of the seam embed on their own
                    // sides and deform 2e-7 of a cell apart at most (times the stretch).
                    const double h = 1e-7;
                    const glm::dvec3 xm = lattice::evaluate_ffd(
                        dims, lattice.rest_points(), lattice::EmbeddingD{last, {s, 1.0 - h, u}});
                    const glm::dvec3 xp = lattice::evaluate_ffd(
                        dims, lattice.rest_points(), lattice::EmbeddingD{first, {s, h, u}});
                    const lattice::EmbedResult em = lattice::embed_point(lattice, xm);
                    const lattice::EmbedResult ep = lattice::embed_point(lattice, xp);
                    if (em.outcome != lattice::EmbedOutcome::inside ||
                        ep.outcome != lattice::EmbedOutcome::inside) {
                        continue;
                    }
                    ++near_pairs;
                    if (em.embedding.cell == last && ep.embedding.cell == first) ++crossed;
                    glm::dmat3 jm, jp, rest_m, rest_p;
                    const glm::dvec3 qm =
                        lattice::evaluate_ffd_jacobian(dims, points, em.embedding, jm);
                    const glm::dvec3 qp =
                        lattice::evaluate_ffd_jacobian(dims, points, ep.embedding, jp);
                    lattice::evaluate_ffd_jacobian(dims, lattice.rest_points(), em.embedding,
                                                   rest_m);
                    lattice::evaluate_ffd_jacobian(dims, lattice.rest_points(), ep.embedding,
                                                   rest_p);
                    near_position = std::max(near_position, glm::length(qm - qp) / size);
                    near_normal =
                        std::max(near_normal, glm::length(deformed_normal(rest_m, jm, normal) -
                                                          deformed_normal(rest_p, jp, normal)));
                }
            }
        }
        const int samples = int(cells.x * cells.z * 20);
        CHECK(worst_position < 1e-6);
        CHECK(worst_jacobian < 1e-6);
        CHECK(worst_normal < 1e-6);
        CHECK(embedded_on_seam == samples);
        CHECK(far_side < 1e-6);
        CHECK(near_pairs == samples);
        CHECK(crossed == samples);
        CHECK(near_position < 1e-6);
        CHECK(near_normal < 1e-6);
        MESSAGE(entry.name << ": across the seam, position " << worst_position << ", Jacobian "
                           << worst_jacobian << ", normal " << worst_normal
                           << "; 1e-7 of a cell to either side, position " << near_position
                           << " cells, normal " << near_normal);
    }
}

TEST_CASE(
    "random points of the shell embed back to themselves; the axis, the caps and beyond are "
    "outside") {
    std::mt19937_64 rng(43);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const std::uint32_t ny = 8;
    const double ripple = 6.0 / std::pow(double(ny), 4.0);  // generators.h

    const lattice::Lattice tube = cylinder({5, ny, 6});
    const offline::CylinderShape& c = tilted_cylinder;
    const Frame f = frame_around(c.top - c.base);
    const double height = glm::length(c.top - c.base);
    const auto tube_point = [&](double r, double angle, double along) {
        return c.base + r * (std::cos(angle) * f.first + std::sin(angle) * f.second) +
               along * f.axis;
    };
    double worst = 0.0;
    int inside = 0;
    for (int n = 0; n < 5000; ++n) {
        const double r =
            c.inner_radius + unit(rng) * (c.outer_radius * (1.0 - ripple) - c.inner_radius);
        const glm::dvec3 x = tube_point(r, 2.0 * pi * unit(rng), height * unit(rng));
        const lattice::EmbedResult result = lattice::embed_point(tube, x);
        if (result.outcome != lattice::EmbedOutcome::inside) continue;
        ++inside;
        worst = std::max(worst, glm::length(lattice::evaluate_ffd(tube.dims(), tube.rest_points(),
                                                                  result.embedding) -
                                            x) /
                                    tube.cell_size(result.embedding.cell));
    }
    CHECK(inside == 5000);
    CHECK(worst < 1e-9);
    int outside = 0;
    for (int n = 0; n < 1000; ++n) {
        const double angle = 2.0 * pi * unit(rng), along = height * unit(rng);
        const glm::dvec3 off[4] = {
            tube_point(c.inner_radius * (1.0 - ripple) * 0.999 * unit(rng), angle, along),
            tube_point(c.outer_radius * (1.0 + 1e-3 + unit(rng)), angle, along),
            tube_point(c.inner_radius + 0.3 * unit(rng), angle, -1e-3 - unit(rng)),
            tube_point(c.inner_radius + 0.3 * unit(rng), angle, height + 1e-3 + unit(rng))};
        for (const glm::dvec3& x : off)
            outside += lattice::embed_point(tube, x).outcome == lattice::EmbedOutcome::outside;
    }
    CHECK(outside == 4000);

    const lattice::Lattice shell = sphere({5, ny, 8});
    const offline::SphereShape& s = tilted_sphere;
    const Frame g = frame_around(s.polar_axis);
    const double top = 0.5 * pi - s.polar_cap;
    const auto shell_point = [&](double r, double longitude, double latitude) {
        return s.center + r * (std::cos(latitude) * (std::cos(longitude) * g.first +
                                                     std::sin(longitude) * g.second) +
                               std::sin(latitude) * g.axis);
    };
    worst = 0.0;
    inside = 0;
    for (int n = 0; n < 5000; ++n) {
        // Clear of the ripple in both angles (it scales the radius by at most 1 - ripple each).
        const double r =
            s.inner_radius + unit(rng) * (s.outer_radius * (1.0 - 2.0 * ripple) - s.inner_radius);
        const glm::dvec3 x =
            shell_point(r, 2.0 * pi * unit(rng), (2.0 * unit(rng) - 1.0) * top * 0.99);
        const lattice::EmbedResult result = lattice::embed_point(shell, x);
        if (result.outcome != lattice::EmbedOutcome::inside) continue;
        ++inside;
        worst = std::max(worst, glm::length(lattice::evaluate_ffd(shell.dims(), shell.rest_points(),
                                                                  result.embedding) -
                                            x) /
                                    shell.cell_size(result.embedding.cell));
    }
    CHECK(inside == 5000);
    CHECK(worst < 1e-9);
    outside = 0;
    for (int n = 0; n < 1000; ++n) {
        const double r = s.inner_radius + 0.5 * unit(rng), longitude = 2.0 * pi * unit(rng);
        const double cap = top + 0.02 + (s.polar_cap - 0.02) * unit(rng);
        const glm::dvec3 off[3] = {
            shell_point(r, longitude, n % 2 == 0 ? cap : -cap),
            shell_point(s.inner_radius * 0.99 * unit(rng), longitude, 0.0),
            shell_point(s.outer_radius * (1.001 + unit(rng)), longitude, 0.5 * top)};
        for (const glm::dvec3& x : off)
            outside += lattice::embed_point(shell, x).outcome == lattice::EmbedOutcome::outside;
    }
    CHECK(outside == 3000);
}

TEST_CASE("extrapolation walks across the seam from the far side") {
    // Cubes far larger than the cells: the LTT's first guess is often cells away.
    const lattice::Lattice lattice = cylinder({5, 12, 5}, tilted_cylinder, {0.02, 1u << 21});
    const lattice::LatticeDims& dims = lattice.dims();
    std::mt19937_64 rng(44);
    std::uniform_real_distribution<double> unit(0.05, 0.95);
    int crossed = 0, total = 0;
    for (int n = 0; n < 500; ++n) {
        const glm::uvec3 c(rng() % 2, 0, rng() % 2);
        const lattice::EmbeddingD truth{dims.cell_index(c),
                                        {unit(rng), 0.3 * unit(rng), unit(rng)}};
        const glm::dvec3 x = lattice::evaluate_ffd(dims, lattice.rest_points(), truth);
        // Start in the last cell of the ring: the answer is one step across the seam.
        const lattice::EmbeddingD guess{dims.cell_index({c.x, dims.cells().y - 1, c.z}),
                                        glm::dvec3(0.5)};
        const lattice::EmbedResult result = lattice::embed_point_from(lattice, x, guess);
        REQUIRE(result.outcome == lattice::EmbedOutcome::inside);
        ++total;
        CHECK(result.embedding.cell == truth.cell);
        CHECK(max_abs(result.embedding.stu - truth.stu) < 1e-9);
        crossed += result.extrapolation_steps == 1 && !result.used_fallback;
        // Cold, from the coarse LTT, too.
        const lattice::EmbedResult cold = lattice::embed_point(lattice, x);
        REQUIRE(cold.outcome == lattice::EmbedOutcome::inside);
        CHECK(cold.embedding.cell == truth.cell);
    }
    CHECK(crossed == total);
}

TEST_CASE("lattice files: a wrapping lattice is version 2 and round-trips; version 1 still loads") {
    const lattice::Lattice tube = cylinder({5, 8, 6});
    const latticeskin::Vector<std::uint8_t> bytes = lattice::save_lattice(tube);
    std::uint32_t version = 0, periodic = 0;
    std::memcpy(&version, bytes.data() + 8, 4);
    std::memcpy(&periodic, bytes.data() + file_header_size + 12, 4);
    CHECK(version == 2);
    CHECK(periodic == 2);
    const Result<lattice::Lattice> loaded = lattice::load_lattice(bytes, "tube.lattice");
    REQUIRE_MESSAGE(loaded.ok(), loaded.status().message());
    CHECK(loaded->dims() == tube.dims());
    CHECK(loaded->ltt() == tube.ltt());
    CHECK(lattice::save_lattice(*loaded) == bytes);
    const glm::dvec3 x = lattice::evaluate_ffd(tube.dims(), tube.rest_points(),
                                               lattice::EmbeddingD{7, {0.25, 0.9, 0.5}});
    const lattice::EmbedResult a = lattice::embed_point(tube, x),
                               b = lattice::embed_point(*loaded, x);
    CHECK(a.embedding.cell == b.embedding.cell);
    CHECK(a.embedding.stu == b.embedding.stu);

    // Periodic axes beyond z are refused (checksum resealed).
    latticeskin::Vector<std::uint8_t> forged(bytes.begin() + file_header_size, bytes.end());
    const std::uint32_t nine = 9;
    std::memcpy(forged.data() + 12, &nine, 4);
    constexpr FileMagic magic = {'L', 'S', 'K', 'L', 'A', 'T', 'T', '\0'};
    const Result<lattice::Lattice> bad =
        lattice::load_lattice(frame_file(magic, 2, forged), "bad.lattice");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.status().message() == "bad.lattice: periodic axes 0x9 name an axis beyond z");

    // A version-1 file, written here field by field as version 1 laid them out (no periodic
    // field): it loads as the same, non-periodic, lattice.
    const Result<lattice::Lattice> box =
        offline::make_box_lattice(lattice::Aabb{{-1, 0, 0}, {1, 1, 2}}, {5, 4, 6});
    REQUIRE(box.ok());
    ByteWriter v1;
    for (const std::uint32_t n : {box->dims().nx, box->dims().ny, box->dims().nz})
        v1.u32(n);
    for (int a = 0; a < 3; ++a)
        v1.u32(box->ltt().dims()[a]);
    for (int a = 0; a < 3; ++a)
        v1.f64(box->ltt().origin()[a]);
    v1.f64(box->ltt().cube_edge());
    for (const glm::dvec3& p : box->rest_points()) {
        for (int a = 0; a < 3; ++a)
            v1.f64(p[a]);
    }
    for (std::uint32_t cube = 0; cube < box->ltt().cube_count(); ++cube)
        v1.u32(box->ltt().cell(cube));
    const latticeskin::Vector<std::uint8_t> old_file = frame_file(magic, 1, v1.data());
    const Result<lattice::Lattice> old = lattice::load_lattice(old_file, "old.lattice");
    REQUIRE_MESSAGE(old.ok(), old.status().message());
    CHECK(old->dims() == box->dims());
    CHECK(old->dims().periodic == 0);
    CHECK(old->ltt() == box->ltt());
    // A lattice that does not wrap is still written as version 1, byte for byte.
    CHECK(lattice::save_lattice(*old) == old_file);
}
