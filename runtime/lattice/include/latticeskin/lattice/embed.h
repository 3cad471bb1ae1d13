// Embedding (offline, double precision): find the cell and (s,t,u) whose Eq. 1 image is a
// given point, as in §4.1-4.3:
//  1. the LTT cube of the point gives the first cell (no cube, or no candidates: outside);
//  2. Newton-Raphson from (0.5,0.5,0.5), damped by a backtracking line search, searching one
//     cell beyond the faces ((s,t,u) in [-1,2]^3), stopped at a residual relative to the cell
//     size or an iteration cap;
//  3. extrapolation: while a parameter left [0,1] (beyond face_tolerance), step the cell by +-1
//     on that axis and solve again from the carried-over parameters, at most
//     max_extrapolation_steps times (at most 63) and never revisiting a cell;
//  4. fallback, when the walk did not end in a cell: solve_in_cell (Newton within [0,1]^3) for
//     every candidate of the cube (cells whose image can reach it, by the convex-hull property)
//     whose bounds contain the point.
// A point is inside only when some cell's Newton converged with (s,t,u) in [0,1]^3 (clamped from
// within face_tolerance), so a point outside the deformable region is reported outside, never
// given a wrong cell. When no cell holds the point but Newton could not decide for some
// candidate, the outcome is not_converged rather than a silent "outside".
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "latticeskin/common/status.h"
#include "latticeskin/lattice/lattice.h"

namespace latticeskin::lattice {

struct EmbedOptions {
    std::uint32_t max_newton_iterations = 50;
    double tolerance = 1e-12;       // Newton residual |q - x|, relative to the cell size
    double face_tolerance = 1e-10;  // in (s,t,u): how far past a face still counts as inside
    std::uint32_t max_extrapolation_steps = 16;
};

enum class EmbedOutcome : std::uint8_t { inside, outside, not_converged };
const char* to_string(EmbedOutcome outcome);

struct EmbedResult {
    EmbeddingD embedding;  // outside_cell unless outcome == inside
    EmbedOutcome outcome = EmbedOutcome::outside;
    std::uint32_t extrapolation_steps = 0;  // §4.3 cell steps taken
    bool used_fallback = false;             // the candidate fallback ran
    std::uint32_t newton_iterations = 0;    // over every cell tried
    // not_converged only: the cell Newton could not decide and its residual (cell sizes).
    std::uint32_t undecided_cell = outside_cell;
    double undecided_residual = 0.0;
};

// x in lattice coordinates (the frame of rest_points()).
EmbedResult embed_point(const Lattice& lattice, const glm::dvec3& x,
                        const EmbedOptions& options = {});

// Warm start: begins at guess.cell with guess.stu (e.g. a new edge midpoint starting from its
// parents' parameters), then extrapolates and falls back exactly like embed_point. A guess
// that is outside or out of range starts from the LTT instead.
EmbedResult embed_point_from(const Lattice& lattice, const glm::dvec3& x, const EmbeddingD& guess,
                             const EmbedOptions& options = {});

struct EmbedStats {
    std::size_t points = 0;
    std::size_t inside = 0;
    std::size_t outside = 0;
    std::size_t not_converged = 0;
    std::size_t extrapolated = 0;         // points that took at least one extrapolation step
    std::size_t extrapolation_steps = 0;  // all steps together
    std::size_t fallback = 0;             // points for which the candidate fallback ran
    std::size_t newton_iterations = 0;

    void add(const EmbedResult& result);
};

// Embeds every point and stores the results as float. Fails with StatusCode::not_converged,
// naming the first such point, when any point is not_converged (out is filled regardless, that
// point marked outside); points outside the region are not an error.
Result<EmbedStats> embed_points(const Lattice& lattice, std::span<const glm::dvec3> points,
                                std::span<Embedding> out, const EmbedOptions& options = {});
Result<EmbedStats> embed_points(const Lattice& lattice, std::span<const glm::vec3> points,
                                std::span<Embedding> out, const EmbedOptions& options = {});

// Newton-Raphson in one cell only, the building block of the above (and of a brute-force search
// over all cells), with (s,t,u) held in [0,1]^3 (projected Newton: parameters on a face that
// the step pushes out stay there while the others continue). converged: residual <= tolerance,
// the cell holds x at stu. left_cell: Newton came to rest on the cell's boundary short of x,
// the closest point of the cell's image, so x lies outside the cell. not_converged: the
// iteration cap, or a stall inside the cell.
enum class CellSolveStatus : std::uint8_t { converged, left_cell, not_converged };

struct CellSolve {
    glm::dvec3 stu{0.5};
    double residual = 0.0;  // |q - x| relative to the cell size
    std::uint32_t iterations = 0;
    CellSolveStatus status = CellSolveStatus::not_converged;
};

CellSolve solve_in_cell(const Lattice& lattice, std::uint32_t cell, const glm::dvec3& x,
                        const glm::dvec3& start, const EmbedOptions& options = {});

// Whether stu lies in [-tolerance, 1+tolerance]^3.
bool inside_unit_cube(const glm::dvec3& stu, double tolerance);

}  // namespace latticeskin::lattice
