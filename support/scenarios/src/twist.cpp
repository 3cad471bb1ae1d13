#include "latticeskin/scenarios/twist.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

#include <latticeskin/character/character.h>
#include <latticeskin/control/dmffd.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/dmffd_builder.h>
#include <latticeskin/offline/generators.h>

namespace latticeskin::scenarios {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr std::size_t samples_around = 96;
constexpr std::size_t samples_along = 96;

// Two unit vectors perpendicular to the axis and to each other.
void perpendiculars(const glm::dvec3& axis, glm::dvec3& first, glm::dvec3& second) {
    const glm::dvec3 w = std::abs(axis.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    first = glm::normalize(w - glm::dot(w, axis) * axis);
    second = glm::cross(axis, first);
}

struct Deviation {
    double max = 0.0;
    double roundness = 0.0;
};

// Eq. 1 of every sample with `points`, against the analytic twist; cross-section by
// cross-section (`around` samples each) the spread of the distances from the axis.
Deviation deviation(const TwistedTube& tube, const lattice::LatticeDims& dims,
                    std::span<const glm::dvec3> points,
                    std::span<const lattice::EmbeddingD> embeddings,
                    std::span<const glm::dvec3> samples) {
    Deviation d;
    for (std::size_t first = 0; first < samples.size(); first += samples_around) {
        double lowest = INFINITY, highest = 0.0;
        for (std::size_t i = first; i < first + samples_around; ++i) {
            const glm::dvec3 q = lattice::evaluate_ffd(dims, points, embeddings[i]);
            d.max = std::max(d.max, glm::length(q - twist_point(tube, samples[i])));
            const double r = glm::length(q - glm::dot(q, tube.axis) * tube.axis);
            lowest = std::min(lowest, r);
            highest = std::max(highest, r);
        }
        d.roundness = std::max(d.roundness, highest - lowest);
    }
    d.max /= tube.radius;
    d.roundness /= tube.radius;
    return d;
}

// The largest distance of the pointwise-twisted lattice's image of the samples from their
// twist, in radii.
Result<double> pointwise_deviation(const lattice::Lattice& lattice, const TwistedTube& tube,
                                   std::span<const glm::dvec3> samples);

}  // namespace

glm::dvec3 twist_point(const TwistedTube& tube, const glm::dvec3& p) {
    const double along = glm::dot(p, tube.axis);
    const glm::dvec3 across = p - along * tube.axis;
    const double angle = tube.twist * along / tube.length;
    return along * tube.axis + std::cos(angle) * across +
           std::sin(angle) * glm::cross(tube.axis, across);
}

Vector<glm::dvec3> tube_surface(const TwistedTube& tube, std::size_t around, std::size_t along) {
    glm::dvec3 first, second;
    perpendiculars(tube.axis, first, second);
    Vector<glm::dvec3> points;
    points.reserve(around * (along + 1));
    for (std::size_t k = 0; k <= along; ++k) {
        for (std::size_t i = 0; i < around; ++i) {
            const double angle = 2.0 * pi * double(i) / double(around);
            points.push_back(tube.length * double(k) / double(along) * tube.axis +
                             tube.radius * (std::cos(angle) * first + std::sin(angle) * second));
        }
    }
    return points;
}

Result<lattice::Lattice> tube_cylinder_lattice(const TwistedTube& tube,
                                               const lattice::LatticeDims& dims) {
    return offline::make_cylinder_lattice(
        dims, {glm::dvec3(0.0), tube.length * tube.axis, 0.75 * tube.radius, 1.25 * tube.radius});
}

Result<lattice::Lattice> tube_box_lattice(const TwistedTube& tube, std::size_t max_control_points) {
    // The region the character layer fits around the tube's bounds (its default margin).
    lattice::Aabb region;
    for (const glm::dvec3& p : tube_surface(tube, samples_around, 1))
        region.extend(p);
    const double margin = character::LatticeFitOptions{}.margin * glm::length(region.extent());
    region.min -= glm::dvec3(margin);
    region.max += glm::dvec3(margin);
    // Every resolution within the budget, judged by the pointwise controller on a coarser
    // sampling of the surface.
    const Vector<glm::dvec3> samples = tube_surface(tube, 24, 24);
    std::optional<lattice::Lattice> best;
    double best_deviation = INFINITY;
    for (std::uint32_t nx = 4; 16 * nx <= max_control_points; ++nx) {
        for (std::uint32_t ny = 4; 4 * nx * ny <= max_control_points; ++ny) {
            for (std::uint32_t nz = 4; nx * ny * nz <= max_control_points; ++nz) {
                Result<lattice::Lattice> box = offline::make_box_lattice(region, {nx, ny, nz});
                if (!box) return box.status();
                Result<double> d = pointwise_deviation(*box, tube, samples);
                if (!d) return d.status();
                if (*d < best_deviation) {
                    best_deviation = *d;
                    best = std::move(box).value();
                }
            }
        }
    }
    if (!best) {
        return invalid_argument(
            format("twist: %zu control points are fewer than a 4x4x4 box", max_control_points));
    }
    return std::move(*best);
}

Result<TwistFit> measure_twist(const lattice::Lattice& lattice, const TwistedTube& tube) {
    const lattice::LatticeDims& dims = lattice.dims();
    const Vector<glm::dvec3> samples = tube_surface(tube, samples_around, samples_along);
    Vector<lattice::EmbeddingD> embeddings(samples.size());
    Vector<glm::dvec3> targets(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const lattice::EmbedResult result = lattice::embed_point(lattice, samples[i]);
        if (result.outcome != lattice::EmbedOutcome::inside) {
            return invalid_argument(format("twist: surface sample %zu is %s the %ux%ux%u lattice",
                                           i, lattice::to_string(result.outcome), dims.nx, dims.ny,
                                           dims.nz));
        }
        embeddings[i] = result.embedding;
        targets[i] = twist_point(tube, samples[i]);
    }
    TwistFit fit;
    fit.lattice = format("%ux%ux%u", dims.nx, dims.ny, dims.nz);
    fit.control_points = dims.point_count();

    Vector<glm::dvec3> points(lattice.rest_points().begin(), lattice.rest_points().end());
    for (glm::dvec3& p : points)
        p = twist_point(tube, p);
    const Deviation pointwise = deviation(tube, dims, points, embeddings, samples);
    fit.max_deviation = pointwise.max;
    fit.roundness = pointwise.roundness;

    Result<control::DmffdSolver> solver =
        offline::build_dmffd_solver(dims, std::span<const lattice::EmbeddingD>(embeddings));
    if (!solver) return solver.status();
    control::DmffdWorkspace workspace(*solver);
    points.assign(lattice.rest_points().begin(), lattice.rest_points().end());
    LATTICESKIN_RETURN_IF_ERROR(solver->apply_targets(std::span<const glm::dvec3>(targets),
                                                      std::span<glm::dvec3>(points), workspace));
    const Deviation retargeted = deviation(tube, dims, points, embeddings, samples);
    fit.retarget_max_deviation = retargeted.max;
    fit.retarget_roundness = retargeted.roundness;
    return fit;
}

namespace {

Result<double> pointwise_deviation(const lattice::Lattice& lattice, const TwistedTube& tube,
                                   std::span<const glm::dvec3> samples) {
    Vector<glm::dvec3> points(lattice.rest_points().begin(), lattice.rest_points().end());
    for (glm::dvec3& p : points)
        p = twist_point(tube, p);
    double worst = 0.0;
    for (const glm::dvec3& x : samples) {
        const lattice::EmbedResult e = lattice::embed_point(lattice, x);
        if (e.outcome != lattice::EmbedOutcome::inside) {
            return invalid_argument("twist: a surface sample is outside the lattice");
        }
        worst =
            std::max(worst, glm::length(lattice::evaluate_ffd(lattice.dims(), points, e.embedding) -
                                        twist_point(tube, x)));
    }
    return worst / tube.radius;
}

}  // namespace

}  // namespace latticeskin::scenarios
