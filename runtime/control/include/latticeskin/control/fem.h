// A physically based controller through the retargeting layer (paper §6.5, §3): a co-rotational
// linear finite element simulation of the object's volume, whose node positions DMFFD
// retargets to the lattice's control points every frame.
//
// Model. Linear tetrahedra (constant strain) of an isotropic linear elastic material, made
// co-rotational (Müller et al. 2002, Müller & Gross 2004): each element's rotation R, the
// rotational part of its deformation gradient F, is factored out, so the elastic force is that
// of linear elasticity in the element's rotated frame, f_a = -V R sigma(sym(R^T F) - I) g_a
// (V: rest volume, g_a: gradient of node a's shape function, sigma = 2 mu eps + lambda tr(eps) I).
// Why this model: it is the standard real-time FEM — linear elasticity where strains are small
// (so it reproduces the closed-form beam deflection the tests check), invariant under the large
// rotations a skeleton makes (plain linear FEM inflates rotated parts), and with a constant,
// symmetric stiffness per element up to the rotation, so an implicit step is one symmetric
// positive definite solve. R is found per element by the rotation extraction of Müller et al.
// 2016 (an iteration on a quaternion, warm-started from the previous step's rotation), which is
// defined for inverted elements too.
//
// Integration: linearised backward Euler (Baraff & Witkin 1998) at a fixed step h,
//     (M + h C + h^2 K) dv = h (f(x) + M g - C v - h K v),   v += dv,  x += h v,
// with the rotated stiffness K = sum R K_e R^T assembled into a sparse block matrix of fixed
// pattern, lumped masses M and Rayleigh damping C = alpha M + beta K, solved by conjugate
// gradients (3x3 block Jacobi preconditioner, warm-started from the previous step). It is
// stable at any step, and at rest (v = dv = 0) it is exactly the static equilibrium
// f(x) + M g = 0, to the solver's tolerance.
//
// Driving. Pinned nodes (offline: those near the bones, see fem_builder.h) follow the layer
// below: their positions are Eq. 1 of the control points the controller receives (the skeletal
// lattice), interpolated linearly across the steps of a frame; the other nodes are elastic, with
// gravity and damping. An update adds its dt to an accumulator and takes as many whole steps as
// it holds (like the mass-spring controller), then retargets: the control points become the
// input plus the least change whose Eq. 1 images of the nodes come closest to the simulated
// positions (DmffdSolver over the nodes' embeddings, cached in the body).
//
// Sharing and cost. FemBody (topology, rest shape, element gradients, masses, the sparse
// pattern, the nodes' embeddings and the DMFFD factorisation) is immutable and shared;
// FemSimulation holds one instance's positions, velocities, rotations, stiffness values and
// solver scratch, allocated when it is made. A step allocates nothing, runs on one thread in a
// fixed order (two runs with the same inputs are bit-identical), and costs one pass over the
// elements plus one sparse product per conjugate-gradient iteration.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/control/controller.h"
#include "latticeskin/control/dmffd.h"
#include "latticeskin/lattice/deform.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::control {

// Four node indices; either orientation.
using Tetrahedron = std::array<std::uint32_t, 4>;

// Units: lengths in lattice units, which glTF defines as metres; gravity is in the frame of the
// control points the controller receives (a character's model space: glTF's y is up).
struct FemParams {
    double youngs_modulus = 3e4;       // Pa; soft tissue is about 1e4 .. 1e5
    double poisson_ratio = 0.3;        // in [0, 0.49]
    double density = 1000.0;           // kg per cubic lattice unit
    double mass_damping = 2.0;         // alpha, 1/s
    double stiffness_damping = 0.005;  // beta, s
    glm::dvec3 gravity{0.0, -9.81, 0.0};
    double time_step = 1.0 / 120.0;          // s, the fixed step h
    std::uint32_t max_steps_per_update = 8;  // a longer update (a hitch) drops the rest
    // Conjugate gradients stop when the residual is below tolerance * |right-hand side|, or
    // after the iteration cap.
    std::uint32_t max_solver_iterations = 100;
    double solver_tolerance = 1e-4;
};

// The DMFFD regularization the retargeting uses by default. Much larger than DMFFD's own
// default on purpose: the nodes are a volume sample, and a control point that barely weighs on
// any node (at the lattice's rim, or near a limb thinner than a cube) would otherwise move far
// for a tiny gain at the nodes and drag the surface vertices beyond the nodes with it. With it,
// such control points stay with the layer below (the skeleton); well-determined ones are
// changed by about 1e-5 of their own influence. Measured on the walker with a coarse body (269
// nodes, fewer than the control points they weigh on): with 1e-8 its surface moved 180 times as
// far from the skeleton's as the nodes did, with 1e-5 1.2 times.
inline constexpr double fem_retarget_regularization = 1e-5;

// Immutable, shared by instances.
class FemBody {
public:
    // nodes: rest positions in lattice coordinates, every one inside the lattice and in some
    // tetrahedron; tetrahedra: valid, distinct node indices, rest volume above 1e-12 of the
    // cube of the mesh's bounding-box diagonal; pinned: node indices that follow the layer
    // below (repeats allowed); retarget: the DMFFD solver over the nodes' embeddings in this
    // lattice, in node order (built offline: offline::build_fem_body makes both). Errors name
    // the element.
    static Result<FemBody> create(const lattice::Lattice& lattice,
                                  std::span<const glm::dvec3> nodes,
                                  std::span<const Tetrahedron> tetrahedra,
                                  std::span<const std::uint32_t> pinned, const FemParams& params,
                                  DmffdSolver retarget);

    const lattice::LatticeDims& dims() const { return dims_; }
    const FemParams& params() const { return params_; }
    std::size_t node_count() const { return rest_.size(); }
    std::size_t tetrahedron_count() const { return tetrahedra_.size(); }
    std::size_t pinned_count() const { return pinned_count_; }
    bool pinned(std::size_t node) const { return pinned_[node] != 0; }
    std::span<const glm::dvec3> rest_positions() const { return rest_; }
    std::span<const Tetrahedron> tetrahedra() const { return tetrahedra_; }
    std::span<const double> masses() const { return masses_; }  // lumped, kg per node
    std::span<const lattice::Embedding> node_embeddings() const { return embeddings_; }
    // The nodes grouped by cell, for Eq. 1 at every node (FfdDeformJob).
    const lattice::CellGroupedEmbeddings& node_groups() const { return groups_; }
    // Retargets the nodes' positions to the lattice.
    const DmffdSolver& solver() const { return solver_; }
    // Lame parameters from the Young's modulus and Poisson's ratio.
    double lambda() const { return lambda_; }
    double mu() const { return mu_; }

private:
    friend class FemSimulation;
    FemBody(lattice::CellGroupedEmbeddings groups, DmffdSolver solver)
        : groups_(std::move(groups)), solver_(std::move(solver)) {}

    lattice::LatticeDims dims_;
    FemParams params_;
    double lambda_ = 0.0, mu_ = 0.0;
    Vector<glm::dvec3> rest_;
    Vector<Tetrahedron> tetrahedra_;
    Vector<std::uint8_t> pinned_;
    std::size_t pinned_count_ = 0;
    Vector<double> masses_;
    // Per tetrahedron: rest volume and the gradients of its four shape functions.
    Vector<double> volumes_;
    Vector<std::array<glm::dvec3, 4>> gradients_;
    // The stiffness matrix's 3x3 block pattern by rows (node pairs sharing a tetrahedron), the
    // diagonal block of each row, and per tetrahedron the block of each (a, b) pair, a * 4 + b.
    Vector<std::uint32_t> row_starts_;
    Vector<std::uint32_t> columns_;
    Vector<std::uint32_t> diagonal_blocks_;
    Vector<std::array<std::uint32_t, 16>> element_blocks_;
    Vector<lattice::Embedding> embeddings_;
    lattice::CellGroupedEmbeddings groups_;
    DmffdSolver solver_;
};

// What the last step's linear solve did.
struct FemSolveStats {
    std::uint32_t iterations = 0;
    double relative_residual = 0.0;  // |residual| / |right-hand side|, 0 for a zero one
};

// Per instance: the simulation alone (FemController adds the retargeting).
class FemSimulation {
public:
    explicit FemSimulation(std::shared_ptr<const FemBody> body);

    const FemBody& body() const { return *body_; }

    // Takes the whole steps of h that the accumulated time holds, the pinned nodes following
    // Eq. 1 of driven_control_points (dims().point_count() of them, finite). The first advance
    // after creation or reset() first puts every node at rest where the driven lattice puts it.
    // Fails on a non-finite control point (the state is left as it was). No allocation.
    Status advance(double dt, std::span<const glm::vec3> driven_control_points);
    void reset();

    // Sets every node's position and velocity (e.g. to teleport the body), as a started
    // simulation; pinned nodes are moved too, until the next step puts them back.
    Status set_state(std::span<const glm::dvec3> positions, std::span<const glm::dvec3> velocities);

    std::span<const glm::dvec3> positions() const { return positions_; }
    std::span<const glm::dvec3> velocities() const { return velocities_; }
    // positions() as float, what the retargeting reads.
    std::span<const glm::vec3> positions_float() const { return positions_float_; }
    std::uint64_t steps_taken() const { return steps_taken_; }
    const FemSolveStats& last_solve() const { return last_solve_; }

private:
    void start(std::span<const glm::vec3> driven_control_points);
    // One step of h with the pinned nodes moving to previous + alpha (current - previous).
    void step(double alpha);
    // out = ((1 + h alpha) M + (h beta + h^2) K) in, free rows only (pinned rows zero).
    void apply_system(std::span<const glm::dvec3> in, std::span<glm::dvec3> out) const;

    std::shared_ptr<const FemBody> body_;
    Vector<glm::dvec3> positions_, velocities_;
    Vector<glm::vec3> positions_float_;
    Vector<glm::dquat> rotations_;       // per tetrahedron, warm start of the extraction
    Vector<glm::dmat3> stiffness_;       // the rotated K, one block per pattern entry
    Vector<glm::dmat3> preconditioner_;  // inverse diagonal blocks of the system
    Vector<glm::dvec3> forces_, rhs_, dv_, residual_, direction_, product_, scaled_;
    Vector<glm::vec3> driven_previous_, driven_current_;  // Eq. 1 at every node
    double accumulator_ = 0.0;
    double system_mass_ = 0.0, system_stiffness_ = 0.0;  // 1 + h alpha, h beta + h^2
    std::uint64_t steps_taken_ = 0;
    FemSolveStats last_solve_;
    bool started_ = false;
    bool driven_known_ = false;  // driven_previous_ holds the last stepped frame's positions
};

// The FEM on a stack, on top of the skeleton: simulates, then retargets the nodes to the lattice
// (the control points it receives are the reference that changes least).
class FemController final : public Controller {
public:
    explicit FemController(std::shared_ptr<const FemBody> body);

    const lattice::LatticeDims& dims() const override { return simulation_.body().dims(); }
    FemSimulation& simulation() { return simulation_; }
    const FemSimulation& simulation() const { return simulation_; }

    Status update(const ControlFrame& frame, std::span<glm::vec3> control_points) override;
    void reset() override { simulation_.reset(); }

private:
    FemSimulation simulation_;
    DmffdWorkspace workspace_;
};

}  // namespace latticeskin::control
