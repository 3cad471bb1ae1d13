#include "latticeskin/control/mass_spring.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include "latticeskin/common/finite.h"

namespace latticeskin::control {

namespace {

constexpr double two_pi = 6.28318530717958647692;
// Fraction of the stability limit the step may use (the bound is for proportional damping;
// the margin covers the rest and springs compressed to half their length).
constexpr double stability_safety = 0.8;
// Steps of up to 1e-9 h short of a whole number still count (accumulated 1/60 s frames).
constexpr double step_slack = 1e-9;

Status check_params(const MassSpringParams& p) {
    if (!(std::isfinite(p.mass) && p.mass > 0.0))
        return invalid_argument(format("mass-spring: mass %g must be finite and > 0", p.mass));
    if (!(std::isfinite(p.spring_frequency) && p.spring_frequency > 0.0)) {
        return invalid_argument(format("mass-spring: spring frequency %g Hz must be finite and > 0",
                                       p.spring_frequency));
    }
    if (!is_finite_non_negative(p.spring_damping_ratio) ||
        !is_finite_non_negative(p.anchor_frequency) ||
        !is_finite_non_negative(p.anchor_damping_ratio)) {
        return invalid_argument(format(
            "mass-spring: spring damping ratio %g, anchor frequency %g Hz and anchor damping "
            "ratio %g must be finite and >= 0",
            p.spring_damping_ratio, p.anchor_frequency, p.anchor_damping_ratio));
    }
    if (!is_finite(p.gravity)) return invalid_argument("mass-spring: gravity is not finite");
    if (!(std::isfinite(p.base_time_step) && p.base_time_step > 0.0 && p.base_time_step <= 1.0)) {
        return invalid_argument(
            format("mass-spring: base time step %g s must be in (0, 1]", p.base_time_step));
    }
    if (p.max_steps_per_update == 0)
        return invalid_argument("mass-spring: max steps per update must be at least 1");
    return {};
}

// Neighbour offsets with the first non-zero component positive, so each pair appears once.
struct Offset {
    int di, dj, dk;
};
constexpr Offset edge_offsets[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
constexpr Offset face_offsets[] = {{1, 1, 0},  {1, -1, 0}, {1, 0, 1},
                                   {1, 0, -1}, {0, 1, 1},  {0, 1, -1}};
constexpr Offset body_offsets[] = {{1, 1, 1}, {1, 1, -1}, {1, -1, 1}, {1, -1, -1}};

}  // namespace

MassSpringParams mass_spring_preset(MassSpringPreset preset) {
    MassSpringParams p;
    switch (preset) {
        case MassSpringPreset::soft:
            p.spring_frequency = 3.0;
            p.spring_damping_ratio = 0.05;
            p.anchor_frequency = 1.5;
            p.anchor_damping_ratio = 0.2;
            p.springs = SpringSet::edges_and_face_diagonals;
            break;
        case MassSpringPreset::medium: break;
        case MassSpringPreset::stiff:
            p.spring_frequency = 20.0;
            p.spring_damping_ratio = 0.1;
            p.anchor_frequency = 8.0;
            p.anchor_damping_ratio = 0.5;
            p.springs = SpringSet::all;
            break;
    }
    return p;
}

Result<SpringNetwork> SpringNetwork::create(const lattice::Lattice& lattice,
                                            const MassSpringParams& params,
                                            std::span<const std::uint32_t> pinned) {
    LATTICESKIN_RETURN_IF_ERROR(check_params(params));
    const lattice::LatticeDims& dims = lattice.dims();
    SpringNetwork network;
    network.dims_ = dims;
    network.params_ = params;
    network.pinned_.assign(dims.point_count(), 0);
    for (std::size_t i = 0; i < pinned.size(); ++i) {
        if (pinned[i] >= dims.point_count()) {
            return invalid_argument(format(
                "mass-spring: pinned[%zu] = %u is not a control point of the %ux%ux%u lattice", i,
                pinned[i], dims.nx, dims.ny, dims.nz));
        }
        network.pinned_[pinned[i]] = 1;
    }

    Vector<Offset> offsets(std::begin(edge_offsets), std::end(edge_offsets));
    if (params.springs != SpringSet::edges)
        offsets.insert(offsets.end(), std::begin(face_offsets), std::end(face_offsets));
    if (params.springs == SpringSet::all)
        offsets.insert(offsets.end(), std::begin(body_offsets), std::end(body_offsets));
    Vector<std::uint32_t> degree(dims.point_count(), 0);
    for (std::uint32_t k = 0; k < dims.nz; ++k) {
        for (std::uint32_t j = 0; j < dims.ny; ++j) {
            for (std::uint32_t i = 0; i < dims.nx; ++i) {
                const auto a = static_cast<std::uint32_t>(dims.point_index(i, j, k));
                for (const Offset& o : offsets) {
                    // Along a periodic axis the neighbours wrap: springs join across the seam.
                    const auto neighbour = [&](int axis, std::uint32_t at, int step) {
                        const std::int64_t n = dims.size(axis), to = std::int64_t(at) + step;
                        return dims.is_periodic(axis) ? (to + n) % n : to;
                    };
                    const std::int64_t ni = neighbour(0, i, o.di), nj = neighbour(1, j, o.dj),
                                       nk = neighbour(2, k, o.dk);
                    if (ni < 0 || nj < 0 || nk < 0 || ni >= dims.nx || nj >= dims.ny ||
                        nk >= dims.nz)
                        continue;
                    const auto b = static_cast<std::uint32_t>(
                        dims.point_index(std::uint32_t(ni), std::uint32_t(nj), std::uint32_t(nk)));
                    network.springs_.push_back({std::min(a, b), std::max(a, b)});
                    ++degree[a];
                    ++degree[b];
                }
            }
        }
    }

    const double m = params.mass;
    const double omega = two_pi * params.spring_frequency;
    const double anchor_omega = two_pi * params.anchor_frequency;
    network.stiffness_ = m * omega * omega;
    network.damping_ = 2.0 * params.spring_damping_ratio * m * omega;
    network.anchor_stiffness_ = m * anchor_omega * anchor_omega;
    network.anchor_damping_ = 2.0 * params.anchor_damping_ratio * m * anchor_omega;

    // Gershgorin bounds of M^-1 K and M^-1 C, then the largest h with h^2 w^2 + 2 h g <= 4.
    const double max_degree = double(*std::max_element(degree.begin(), degree.end()));
    const double w2 = (2.0 * max_degree * network.stiffness_ + network.anchor_stiffness_) / m;
    const double g = (2.0 * max_degree * network.damping_ + network.anchor_damping_) / m;
    const double stable = (std::sqrt(g * g + 4.0 * w2) - g) / w2;
    const double limit = stability_safety * stable;
    const double substeps = std::max(1.0, std::ceil(params.base_time_step / limit));
    network.time_step_ = params.base_time_step / substeps;
    return network;
}

MassSpringController::MassSpringController(std::shared_ptr<const SpringNetwork> network)
    : network_(std::move(network)) {
    assert(network_ != nullptr);
    const std::size_t n = network_->dims().point_count();
    positions_.resize(n);
    velocities_.resize(n);
    forces_.resize(n);
    anchors_.resize(n);
    external_.assign(n, glm::dvec3(0.0));
    driven_previous_.resize(n);
    driven_current_.resize(n);
}

void MassSpringController::reset() {
    started_ = false;
    accumulator_ = 0.0;
    steps_taken_ = 0;
}

void MassSpringController::step(double alpha, double velocity_scale) {
    const SpringNetwork& net = *network_;
    const MassSpringParams& params = net.params();
    const double h = net.time_step(), m = params.mass;
    const double k = net.stiffness(), c = net.damping();
    const double ka = net.anchor_stiffness(), ca = net.anchor_damping();
    const std::size_t n = positions_.size();
    const glm::dvec3 weight = m * params.gravity;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 span = driven_current_[i] - driven_previous_[i];
        anchors_[i] = driven_previous_[i] + alpha * span;
        const glm::dvec3 anchor_velocity = velocity_scale * span;
        forces_[i] = weight + external_[i] - ka * (positions_[i] - anchors_[i]) -
                     ca * (velocities_[i] - anchor_velocity);
    }
    for (const Spring& s : net.springs()) {
        const glm::dvec3 d = positions_[s.b] - positions_[s.a];
        const double length = glm::length(d);
        if (!(length > 0.0)) continue;  // coincident masses: no direction to push along
        const glm::dvec3 dir = d * (1.0 / length);
        // A spring's rest length is its length in the driven lattice: the layers below may bend
        // it (a skeleton does), and secondary motion must settle on their shape, not on the
        // lattice's rest shape.
        const double rest_length = glm::length(anchors_[s.b] - anchors_[s.a]);
        const double tension =
            k * (length - rest_length) + c * glm::dot(velocities_[s.b] - velocities_[s.a], dir);
        forces_[s.a] += tension * dir;
        forces_[s.b] -= tension * dir;
    }
    const double h_over_m = h / m;
    for (std::size_t i = 0; i < n; ++i) {
        if (net.pinned(i)) {
            const glm::dvec3 span = driven_current_[i] - driven_previous_[i];
            positions_[i] = driven_previous_[i] + alpha * span;
            velocities_[i] = velocity_scale * span;
        } else {
            velocities_[i] += h_over_m * forces_[i];
            positions_[i] += h * velocities_[i];
        }
    }
}

Status MassSpringController::update(const ControlFrame& frame,
                                    std::span<glm::vec3> control_points) {
    LATTICESKIN_RETURN_IF_ERROR(check_frame("mass-spring", dims(), frame, control_points));
    const std::size_t n = positions_.size();
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_finite(glm::dvec3(control_points[i])) || !is_finite(external_[i])) {
            return invalid_argument(format(
                "mass-spring: control point %zu: driven position or external force is not finite",
                i));
        }
    }
    for (std::size_t i = 0; i < n; ++i)
        driven_current_[i] = glm::dvec3(control_points[i]);
    if (!started_) {
        std::copy(driven_current_.begin(), driven_current_.end(), positions_.begin());
        std::copy(driven_current_.begin(), driven_current_.end(), driven_previous_.begin());
        std::fill(velocities_.begin(), velocities_.end(), glm::dvec3(0.0));
        started_ = true;
    }

    const double h = network_->time_step();
    accumulator_ += frame.dt;
    double whole = std::floor(accumulator_ / h + step_slack);
    const double cap = double(network_->params().max_steps_per_update);
    if (whole > cap) {
        whole = cap;
        accumulator_ = 0.0;  // a hitch: drop the time the cap leaves over
    } else {
        accumulator_ = std::max(0.0, accumulator_ - whole * h);
    }
    const auto steps = static_cast<std::uint32_t>(whole);
    if (steps > 0) {
        const double velocity_scale = 1.0 / (whole * h);
        for (std::uint32_t s = 1; s <= steps; ++s)
            step(double(s) / whole, velocity_scale);
        std::copy(driven_current_.begin(), driven_current_.end(), driven_previous_.begin());
        steps_taken_ += steps;
    }
    for (std::size_t i = 0; i < n; ++i)
        control_points[i] = glm::vec3(positions_[i]);
    return {};
}

}  // namespace latticeskin::control
