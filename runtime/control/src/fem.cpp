#include "latticeskin/control/fem.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include "latticeskin/common/finite.h"
#include "latticeskin/lattice/embed.h"

namespace latticeskin::control {

namespace {

// Largest body accepted (nodes, and tetrahedra): the pattern's 32-bit block indices, with room.
constexpr std::size_t max_fem_elements = std::size_t(1) << 24;
// Steps of up to 1e-9 h short of a whole number still count (accumulated 1/60 s frames).
constexpr double step_slack = 1e-9;
// Rotation extraction: at most a few iterations per step (its convergence is linear, and it is
// warm-started from the previous step, so a rotation that is not yet exact keeps converging over
// the following steps; a static equilibrium is reached with exact rotations), and the angle
// below which it has converged.
constexpr int rotation_iterations = 4;
constexpr double rotation_converged = 1e-9;

Status check_params(const FemParams& p) {
    if (!(std::isfinite(p.youngs_modulus) && p.youngs_modulus > 0.0)) {
        return invalid_argument(
            format("FEM: Young's modulus %g must be finite and > 0", p.youngs_modulus));
    }
    if (!(p.poisson_ratio >= 0.0 && p.poisson_ratio <= 0.49)) {
        return invalid_argument(
            format("FEM: Poisson's ratio %g must be in [0, 0.49]", p.poisson_ratio));
    }
    if (!(std::isfinite(p.density) && p.density > 0.0))
        return invalid_argument(format("FEM: density %g must be finite and > 0", p.density));
    if (!is_finite_non_negative(p.mass_damping) || !is_finite_non_negative(p.stiffness_damping)) {
        return invalid_argument(format("FEM: damping (alpha %g, beta %g) must be finite and >= 0",
                                       p.mass_damping, p.stiffness_damping));
    }
    if (!is_finite(p.gravity)) return invalid_argument("FEM: gravity is not finite");
    if (!(std::isfinite(p.time_step) && p.time_step > 0.0 && p.time_step <= 1.0))
        return invalid_argument(format("FEM: time step %g s must be in (0, 1]", p.time_step));
    if (p.max_steps_per_update == 0 || p.max_solver_iterations == 0)
        return invalid_argument("FEM: max steps per update and solver iterations must be >= 1");
    if (!(std::isfinite(p.solver_tolerance) && p.solver_tolerance > 0.0 &&
          p.solver_tolerance < 1.0)) {
        return invalid_argument(
            format("FEM: solver tolerance %g must be in (0, 1)", p.solver_tolerance));
    }
    return {};
}

// The rotation of a deformation gradient, by Müller, Bender, Chentanez and Macklin, "A robust
// method to extract the rotational part of deformations" (2016): q is rotated by the angular
// velocity that aligns its frame with F's columns until it stops moving. Warm-started, so the
// rotation is continuous in time, also through an inverted element.
void extract_rotation(const glm::dmat3& f, glm::dquat& q) {
    for (int i = 0; i < rotation_iterations; ++i) {
        const glm::dmat3 r = glm::mat3_cast(q);
        const glm::dvec3 torque =
            glm::cross(r[0], f[0]) + glm::cross(r[1], f[1]) + glm::cross(r[2], f[2]);
        const double alignment =
            std::abs(glm::dot(r[0], f[0]) + glm::dot(r[1], f[1]) + glm::dot(r[2], f[2]));
        const glm::dvec3 omega = torque * (1.0 / (alignment + 1e-9));
        const double angle = glm::length(omega);
        if (!(angle > rotation_converged)) break;
        q = glm::normalize(glm::angleAxis(angle, omega / angle) * q);
    }
}

double sum_of_dots(std::span<const glm::dvec3> a, std::span<const glm::dvec3> b) {
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        sum += glm::dot(a[i], b[i]);
    return sum;
}

}  // namespace

Result<FemBody> FemBody::create(const lattice::Lattice& lattice, std::span<const glm::dvec3> nodes,
                                std::span<const Tetrahedron> tetrahedra,
                                std::span<const std::uint32_t> pinned, const FemParams& params,
                                DmffdSolver retarget) {
    LATTICESKIN_RETURN_IF_ERROR(check_params(params));
    const std::size_t n = nodes.size(), m = tetrahedra.size();
    if (n < 4 || m == 0) {
        return invalid_argument(
            format("FEM: %zu nodes and %zu tetrahedra, at least 4 and 1 needed", n, m));
    }
    if (n > max_fem_elements || m > max_fem_elements) {
        return invalid_argument(
            format("FEM: %zu nodes and %zu tetrahedra, at most %zu each", n, m, max_fem_elements));
    }
    lattice::Aabb bounds;
    for (std::size_t i = 0; i < n; ++i) {
        if (!is_finite(nodes[i])) return invalid_argument(format("FEM: node %zu is not finite", i));
        bounds.extend(nodes[i]);
    }
    for (std::size_t i = 0; i < pinned.size(); ++i) {
        if (pinned[i] >= n) {
            return invalid_argument(
                format("FEM: pinned[%zu] = %u, the body has %zu nodes", i, pinned[i], n));
        }
    }
    const double diagonal = glm::length(bounds.extent());
    const double min_volume = 1e-12 * diagonal * diagonal * diagonal;

    // Element gradients, volumes and lumped masses.
    Vector<double> volumes(m), masses(n, 0.0);
    Vector<std::array<glm::dvec3, 4>> gradients(m);
    for (std::size_t e = 0; e < m; ++e) {
        const Tetrahedron& t = tetrahedra[e];
        for (int a = 0; a < 4; ++a) {
            if (t[a] >= n) {
                return invalid_argument(
                    format("FEM: tetrahedra[%zu] has node %u, the body has %zu", e, t[a], n));
            }
            for (int b = 0; b < a; ++b) {
                if (t[a] == t[b]) {
                    return invalid_argument(
                        format("FEM: tetrahedra[%zu] repeats node %u", e, t[a]));
                }
            }
        }
        const glm::dvec3 x0 = nodes[t[0]];
        const glm::dmat3 edges(nodes[t[1]] - x0, nodes[t[2]] - x0, nodes[t[3]] - x0);
        const double det = glm::determinant(edges);
        volumes[e] = std::abs(det) / 6.0;
        if (!(volumes[e] > min_volume)) {
            return invalid_argument(
                format("FEM: tetrahedra[%zu] (nodes %u %u %u %u) is degenerate: volume %g", e, t[0],
                       t[1], t[2], t[3], volumes[e]));
        }
        // Rows of the inverse edge matrix are the gradients of shape functions 1..3.
        const glm::dmat3 inverse_transposed = glm::transpose(glm::inverse(edges));
        gradients[e] = {-(inverse_transposed[0] + inverse_transposed[1] + inverse_transposed[2]),
                        inverse_transposed[0], inverse_transposed[1], inverse_transposed[2]};
        for (int a = 0; a < 4; ++a)
            masses[t[a]] += 0.25 * params.density * volumes[e];
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (!(masses[i] > 0.0))
            return invalid_argument(format("FEM: node %zu is in no tetrahedron", i));
    }

    // Every node inside the lattice: the retargeting needs its embedding.
    Vector<lattice::Embedding> embeddings(n);
    Result<lattice::EmbedStats> embedded = lattice::embed_points(lattice, nodes, embeddings);
    if (!embedded) return Status(embedded.status()).with_context("FEM: ");
    for (std::size_t i = 0; i < n; ++i) {
        if (!embeddings[i].inside()) {
            return invalid_argument(format("FEM: node %zu at (%g, %g, %g) is outside the lattice",
                                           i, nodes[i].x, nodes[i].y, nodes[i].z));
        }
    }
    Vector<glm::vec3> rest_float(nodes.begin(), nodes.end());
    Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(lattice.dims(), embeddings, rest_float);
    if (!groups) return Status(groups.status()).with_context("FEM: ");
    if (retarget.dims() != lattice.dims() || retarget.point_count() != n) {
        return invalid_argument(
            format("FEM: the retargeting solver has %zu points on a %ux%ux%u lattice, the body %zu "
                   "nodes on a %ux%ux%u one",
                   retarget.point_count(), retarget.dims().nx, retarget.dims().ny,
                   retarget.dims().nz, n, lattice.dims().nx, lattice.dims().ny, lattice.dims().nz));
    }

    FemBody body(std::move(groups).value(), std::move(retarget));
    body.dims_ = lattice.dims();
    body.params_ = params;
    const double e_modulus = params.youngs_modulus, nu = params.poisson_ratio;
    body.lambda_ = e_modulus * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    body.mu_ = e_modulus / (2.0 * (1.0 + nu));
    body.rest_.assign(nodes.begin(), nodes.end());
    body.tetrahedra_.assign(tetrahedra.begin(), tetrahedra.end());
    body.pinned_.assign(n, 0);
    for (const std::uint32_t p : pinned)
        body.pinned_[p] = 1;
    body.pinned_count_ = std::size_t(std::count(body.pinned_.begin(), body.pinned_.end(), 1));
    body.masses_ = std::move(masses);
    body.volumes_ = std::move(volumes);
    body.gradients_ = std::move(gradients);
    body.embeddings_ = std::move(embeddings);

    // The block pattern: node pairs that share a tetrahedron, sorted by row then column.
    Vector<std::uint64_t> pairs;
    pairs.reserve(16 * m);
    for (const Tetrahedron& t : tetrahedra) {
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b)
                pairs.push_back((std::uint64_t(t[a]) << 32) | t[b]);
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    body.row_starts_.assign(n + 1, 0);
    body.columns_.resize(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
        ++body.row_starts_[(pairs[k] >> 32) + 1];
        body.columns_[k] = static_cast<std::uint32_t>(pairs[k] & 0xFFFFFFFFu);
    }
    for (std::size_t i = 0; i < n; ++i)
        body.row_starts_[i + 1] += body.row_starts_[i];
    const auto block_of = [&](std::uint32_t row, std::uint32_t column) {
        const auto begin = body.columns_.begin() + body.row_starts_[row];
        const auto end = body.columns_.begin() + body.row_starts_[row + 1];
        return static_cast<std::uint32_t>(std::lower_bound(begin, end, column) -
                                          body.columns_.begin());
    };
    body.diagonal_blocks_.resize(n);
    for (std::uint32_t i = 0; i < n; ++i)
        body.diagonal_blocks_[i] = block_of(i, i);
    body.element_blocks_.resize(m);
    for (std::size_t e = 0; e < m; ++e) {
        const Tetrahedron& t = tetrahedra[e];
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b)
                body.element_blocks_[e][a * 4 + b] = block_of(t[a], t[b]);
    }
    return body;
}

FemSimulation::FemSimulation(std::shared_ptr<const FemBody> body) : body_(std::move(body)) {
    assert(body_ != nullptr);
    const std::size_t n = body_->node_count();
    positions_.resize(n);
    velocities_.resize(n);
    positions_float_.resize(n);
    rotations_.assign(body_->tetrahedron_count(), glm::dquat(1.0, 0.0, 0.0, 0.0));
    stiffness_.resize(body_->columns_.size());
    preconditioner_.resize(n);
    for (Vector<glm::dvec3>* v :
         {&forces_, &rhs_, &dv_, &residual_, &direction_, &product_, &scaled_})
        v->assign(n, glm::dvec3(0.0));
    driven_previous_.resize(n);
    driven_current_.resize(n);
    const FemParams& p = body_->params();
    system_mass_ = 1.0 + p.time_step * p.mass_damping;
    system_stiffness_ = p.time_step * p.stiffness_damping + p.time_step * p.time_step;
}

void FemSimulation::reset() {
    started_ = false;
    accumulator_ = 0.0;
    steps_taken_ = 0;
    last_solve_ = {};
}

void FemSimulation::start(std::span<const glm::vec3> driven) {
    for (std::size_t i = 0; i < positions_.size(); ++i)
        positions_[i] = glm::dvec3(driven[i]);
    std::fill(velocities_.begin(), velocities_.end(), glm::dvec3(0.0));
    std::fill(dv_.begin(), dv_.end(), glm::dvec3(0.0));
    std::fill(rotations_.begin(), rotations_.end(), glm::dquat(1.0, 0.0, 0.0, 0.0));
    started_ = true;
}

Status FemSimulation::set_state(std::span<const glm::dvec3> positions,
                                std::span<const glm::dvec3> velocities) {
    if (positions.size() != positions_.size() || velocities.size() != velocities_.size()) {
        return invalid_argument(format("FEM: %zu positions and %zu velocities for %zu nodes",
                                       positions.size(), velocities.size(), positions_.size()));
    }
    for (std::size_t i = 0; i < positions.size(); ++i) {
        if (!is_finite(positions[i]) || !is_finite(velocities[i]))
            return invalid_argument(format("FEM: node %zu: state is not finite", i));
    }
    std::copy(positions.begin(), positions.end(), positions_.begin());
    std::copy(velocities.begin(), velocities.end(), velocities_.begin());
    for (std::size_t i = 0; i < positions_.size(); ++i)
        positions_float_[i] = glm::vec3(positions_[i]);
    std::fill(dv_.begin(), dv_.end(), glm::dvec3(0.0));
    if (!started_) {
        std::fill(rotations_.begin(), rotations_.end(), glm::dquat(1.0, 0.0, 0.0, 0.0));
        started_ = true;
        driven_known_ = false;
    }
    return {};
}

Status FemSimulation::advance(double dt, std::span<const glm::vec3> driven_control_points) {
    const FemBody& body = *body_;
    LATTICESKIN_RETURN_IF_ERROR(check_frame("FEM", body.dims(), {dt}, driven_control_points));
    for (std::size_t i = 0; i < driven_control_points.size(); ++i) {
        if (!is_finite(glm::dvec3(driven_control_points[i])))
            return invalid_argument(format("FEM: control point %zu is not finite", i));
    }
    const lattice::FfdDeformJob deform{&body.groups_, driven_control_points, driven_current_};
    if (!deform.run()) return deform.validate();
    if (!started_) {
        start(driven_current_);
        driven_known_ = false;
    }
    if (!driven_known_) {
        std::copy(driven_current_.begin(), driven_current_.end(), driven_previous_.begin());
        driven_known_ = true;
    }

    const double h = body.params().time_step;
    accumulator_ += dt;
    double whole = std::floor(accumulator_ / h + step_slack);
    const double cap = double(body.params().max_steps_per_update);
    if (whole > cap) {
        whole = cap;
        accumulator_ = 0.0;  // a hitch: drop the time the cap leaves over
    } else {
        accumulator_ = std::max(0.0, accumulator_ - whole * h);
    }
    const auto steps = static_cast<std::uint32_t>(whole);
    if (steps > 0) {
        for (std::uint32_t s = 1; s <= steps; ++s)
            step(double(s) / whole);
        std::copy(driven_current_.begin(), driven_current_.end(), driven_previous_.begin());
        steps_taken_ += steps;
    }
    for (std::size_t i = 0; i < positions_.size(); ++i)
        positions_float_[i] = glm::vec3(positions_[i]);
    return {};
}

void FemSimulation::apply_system(std::span<const glm::dvec3> in, std::span<glm::dvec3> out) const {
    const FemBody& body = *body_;
    for (std::size_t i = 0; i < in.size(); ++i) {
        if (body.pinned_[i]) {
            out[i] = glm::dvec3(0.0);
            continue;
        }
        glm::dvec3 sum(0.0);
        for (std::uint32_t k = body.row_starts_[i]; k < body.row_starts_[i + 1]; ++k)
            sum += stiffness_[k] * in[body.columns_[k]];
        out[i] = system_mass_ * body.masses_[i] * in[i] + system_stiffness_ * sum;
    }
}

void FemSimulation::step(double alpha) {
    const FemBody& body = *body_;
    const FemParams& params = body.params();
    const double h = params.time_step;
    const double lambda = body.lambda_, mu = body.mu_;
    const std::size_t n = positions_.size();

    // Elastic forces and the rotated stiffness at the current positions.
    std::fill(stiffness_.begin(), stiffness_.end(), glm::dmat3(0.0));
    for (std::size_t i = 0; i < n; ++i)
        forces_[i] = body.masses_[i] * params.gravity;
    for (std::size_t e = 0; e < body.tetrahedra_.size(); ++e) {
        const Tetrahedron& t = body.tetrahedra_[e];
        const std::array<glm::dvec3, 4>& g = body.gradients_[e];
        const double volume = body.volumes_[e];
        glm::dmat3 f(0.0);
        for (int a = 0; a < 4; ++a)
            f += glm::outerProduct(positions_[t[a]], g[a]);
        extract_rotation(f, rotations_[e]);
        const glm::dmat3 r = glm::mat3_cast(rotations_[e]);
        const glm::dmat3 rotated = glm::transpose(r) * f;
        const glm::dmat3 strain = 0.5 * (rotated + glm::transpose(rotated)) - glm::dmat3(1.0);
        const double trace = strain[0][0] + strain[1][1] + strain[2][2];
        const glm::dmat3 stress = 2.0 * mu * strain + lambda * trace * glm::dmat3(1.0);
        const glm::dmat3 piola = volume * (r * stress);
        glm::dvec3 rg[4];
        for (int a = 0; a < 4; ++a) {
            forces_[t[a]] -= piola * g[a];
            rg[a] = r * g[a];
        }
        const std::array<std::uint32_t, 16>& blocks = body.element_blocks_[e];
        for (int a = 0; a < 4; ++a) {
            for (int b = a; b < 4; ++b) {
                // R K_ab R^T with K_ab = V (mu (g_a . g_b) I + mu g_b g_a^T + lambda g_a g_b^T);
                // K_ba is its transpose.
                glm::dmat3 k = (mu * volume) * glm::outerProduct(rg[b], rg[a]) +
                               (lambda * volume) * glm::outerProduct(rg[a], rg[b]);
                const double diagonal = mu * volume * glm::dot(g[a], g[b]);
                k[0][0] += diagonal;
                k[1][1] += diagonal;
                k[2][2] += diagonal;
                stiffness_[blocks[a * 4 + b]] += k;
                if (b != a) stiffness_[blocks[b * 4 + a]] += glm::transpose(k);
            }
        }
    }

    // rhs = h (f - alpha M v - (beta + h) K v) on free rows; pinned nodes get the velocity
    // change that lands them on their driven positions.
    const double damping = params.stiffness_damping + h;
    for (std::size_t i = 0; i < n; ++i) {
        glm::dvec3 kv(0.0);
        for (std::uint32_t k = body.row_starts_[i]; k < body.row_starts_[i + 1]; ++k)
            kv += stiffness_[k] * velocities_[body.columns_[k]];
        rhs_[i] = h * (forces_[i] - params.mass_damping * body.masses_[i] * velocities_[i] -
                       damping * kv);
        if (body.pinned_[i]) {
            const glm::dvec3 target =
                glm::dvec3(driven_previous_[i]) +
                alpha * (glm::dvec3(driven_current_[i]) - glm::dvec3(driven_previous_[i]));
            dv_[i] = (target - positions_[i]) / h - velocities_[i];
        }
        const glm::dmat3 diagonal = system_mass_ * body.masses_[i] * glm::dmat3(1.0) +
                                    system_stiffness_ * stiffness_[body.diagonal_blocks_[i]];
        preconditioner_[i] = glm::inverse(diagonal);
    }

    // The right-hand side with the pinned velocity changes moved over, and its norm.
    for (std::size_t i = 0; i < n; ++i)
        direction_[i] = body.pinned_[i] ? dv_[i] : glm::dvec3(0.0);
    apply_system(direction_, product_);
    double rhs_norm2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        rhs_[i] = body.pinned_[i] ? glm::dvec3(0.0) : rhs_[i] - product_[i];
        rhs_norm2 += glm::dot(rhs_[i], rhs_[i]);
    }
    // Conjugate gradients on the free rows, from the previous step's velocity change.
    if (rhs_norm2 == 0.0) {  // at rest: nothing to solve for (and no residual to shrink)
        for (std::size_t i = 0; i < n; ++i)
            if (!body.pinned_[i]) dv_[i] = glm::dvec3(0.0);
    }
    for (std::size_t i = 0; i < n; ++i)
        direction_[i] = body.pinned_[i] ? glm::dvec3(0.0) : dv_[i];
    apply_system(direction_, product_);
    for (std::size_t i = 0; i < n; ++i) {
        residual_[i] = rhs_[i] - product_[i];
        scaled_[i] = preconditioner_[i] * residual_[i];
        direction_[i] = scaled_[i];
    }
    const double goal2 = params.solver_tolerance * params.solver_tolerance * rhs_norm2;
    double residual2 = sum_of_dots(residual_, residual_);
    double rz = sum_of_dots(residual_, scaled_);
    std::uint32_t iteration = 0;
    for (; iteration < params.max_solver_iterations && residual2 > goal2; ++iteration) {
        apply_system(direction_, product_);
        const double curvature = sum_of_dots(direction_, product_);
        if (!(curvature > 0.0)) break;
        const double a = rz / curvature;
        for (std::size_t i = 0; i < n; ++i) {
            dv_[i] += a * direction_[i];
            residual_[i] -= a * product_[i];
            scaled_[i] = preconditioner_[i] * residual_[i];
        }
        residual2 = sum_of_dots(residual_, residual_);
        const double rz_next = sum_of_dots(residual_, scaled_);
        const double beta = rz_next / rz;
        rz = rz_next;
        for (std::size_t i = 0; i < n; ++i)
            direction_[i] = scaled_[i] + beta * direction_[i];
    }
    last_solve_ = {iteration, rhs_norm2 > 0.0 ? std::sqrt(residual2 / rhs_norm2) : 0.0};

    for (std::size_t i = 0; i < n; ++i) {
        velocities_[i] += dv_[i];
        positions_[i] += h * velocities_[i];
    }
}

FemController::FemController(std::shared_ptr<const FemBody> body)
    : simulation_(std::move(body)), workspace_(simulation_.body().solver()) {}

Status FemController::update(const ControlFrame& frame, std::span<glm::vec3> control_points) {
    LATTICESKIN_RETURN_IF_ERROR(check_frame("FEM controller", dims(), frame, control_points));
    LATTICESKIN_RETURN_IF_ERROR(simulation_.advance(frame.dt, control_points));
    return retarget(simulation_.body().solver(), control_points, simulation_.positions_float(),
                    control_points, workspace_);
}

}  // namespace latticeskin::control
