// Building a DMFFD solver (paper §6.3; what it solves: latticeskin/control/dmffd.h): the points'
// B-spline weights and the sparse Cholesky factorisation (Eigen, fill-reducing order, double
// precision) of their Gram matrix, which the runtime's DmffdSolver applies per frame.
#pragma once

#include <span>

#include "latticeskin/common/status.h"
#include "latticeskin/control/dmffd.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::offline {

struct DmffdOptions {
    // lambda relative to the mean diagonal of G. Tiny by default, so that solves are the
    // least-squares / least-norm ones (residuals and reachable targets to ~1e-9). A is often
    // ill-conditioned (a control point near a lattice corner barely moves any point), and an
    // exact least-squares fit may then move such control points far for a tiny gain; a larger
    // value (e.g. 1e-8) damps them, trading a little accuracy for smaller, smoother changes.
    double regularization = 1e-12;
};

// The solver for `points`, the embeddings of the points to steer (read only): at least one and
// at most 2^18, every one inside the lattice with (s,t,u) in [0,1]^3, else invalid_argument
// naming the point. A Gram matrix that stays singular with the regularization raised to 1e-6 is
// invalid_data. Allocates about 2 KB per point while building; no threads.
Result<control::DmffdSolver> build_dmffd_solver(const lattice::LatticeDims& dims,
                                                std::span<const lattice::Embedding> points,
                                                const DmffdOptions& options = {});
Result<control::DmffdSolver> build_dmffd_solver(const lattice::LatticeDims& dims,
                                                std::span<const lattice::EmbeddingD> points,
                                                const DmffdOptions& options = {});

}  // namespace latticeskin::offline
