// Renderer::check_paths: how the default FFD path is chosen for a GL implementation.
//
// A 6x6x6 probe lattice, bent and twisted, deforms 16,384 vertices spread over all 27 cells.
// Every path evaluates them with normals through transform feedback; the texture and buffer
// paths are compared with the uniform path (the reference) and are eligible when they match
// within PathCheck::tolerance. Then each path's vertex stage is timed (7 interleaved rounds; the
// fastest round of each, since other work on the machine only ever slows a round down) and the
// fastest eligible path becomes the default. On llvmpipe the texture path
// matches (its filtering is full fp32) but the buffer path is fastest; on GPUs whose filtering
// uses ~8-bit weights the texture path is not eligible.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "latticeskin/common/memory.h"
#include "renderer_impl.h"

namespace latticeskin::gl {

namespace {

constexpr LatticeShape kProbeLattice{6, 6, 6};
constexpr std::uint32_t kProbeVertices = 16384;
constexpr int kTimingRounds = 7;

// A smooth, non-affine deformation of the regular grid (i, j, k).
glm::vec3 probe_control_point(int i, int j, int k) {
    const glm::vec3 p(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
    return p + glm::vec3(0.35f * std::sin(0.9f * p.y + 0.4f * p.z), 0.3f * std::cos(0.7f * p.x),
                         0.25f * std::sin(p.x + 0.5f * p.y));
}

// Deterministic values in [0,1) (a 32-bit integer hash), so every run probes the same points.
float unit_hash(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return static_cast<float>(x >> 8) * (1.0f / 16777216.0f);
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

}  // namespace

Result<PathCheck> Renderer::check_paths() {
    Impl& r = *impl_;
    const FfdPath active = r.path;

    Vector<glm::vec3> control_points;
    glm::vec3 low(1e30f), high(-1e30f);
    for (int k = 0; k < kProbeLattice.nz; ++k) {
        for (int j = 0; j < kProbeLattice.ny; ++j) {
            for (int i = 0; i < kProbeLattice.nx; ++i) {
                control_points.push_back(probe_control_point(i, j, k));
                low = glm::min(low, control_points.back());
                high = glm::max(high, control_points.back());
            }
        }
    }
    const double diagonal = glm::length(glm::dvec3(high - low));

    Vector<glm::vec3> rest(kProbeVertices, glm::vec3(0.0f));
    Vector<glm::vec3> normals(kProbeVertices), stu(kProbeVertices);
    Vector<std::uint32_t> cells(kProbeVertices);
    for (std::uint32_t v = 0; v < kProbeVertices; ++v) {
        cells[v] = v % kProbeLattice.cell_count();
        stu[v] = glm::vec3(unit_hash(3 * v), unit_hash(3 * v + 1), unit_hash(3 * v + 2));
        normals[v] = glm::normalize(
            glm::vec3(unit_hash(v + 0x10000u), unit_hash(v + 0x20000u), unit_hash(v + 0x30000u)) -
            0.5f + glm::vec3(0.0f, 0.0f, 1e-3f));
    }
    MeshLayout layout;
    layout.lattice = kProbeLattice;
    Result<MeshBuffers> mesh = create_mesh(layout);
    if (!mesh) return mesh.status();
    VertexStreams streams;
    streams.positions = rest;
    streams.normals = normals;
    streams.cells = cells;
    streams.stu = stu;
    streams.lattice_normals = normals;
    const VertexRange all{0, kProbeVertices};
    LATTICESKIN_RETURN_IF_ERROR(mesh->upload_vertices(streams, std::span(&all, 1)));
    Result<DeformerBuffers> deformer = create_deformer(kProbeLattice, 0);
    if (!deformer) return deformer.status();
    LATTICESKIN_RETURN_IF_ERROR(deformer->set_control_points(control_points));

    Vector<glm::vec3> positions[kFfdPathCount], deformed_normals[kFfdPathCount];
    for (int p = 0; p < kFfdPathCount; ++p) {
        r.path = static_cast<FfdPath>(p);
        positions[p].resize(kProbeVertices);
        deformed_normals[p].resize(kProbeVertices);
        Status status = deform_vertices(*mesh, &*deformer, Deformation::lattice, all, positions[p],
                                        deformed_normals[p]);
        if (!status) {
            r.path = active;
            return status.with_context(format("GL: check_paths (%s path): ", to_string(r.path)));
        }
    }
    PathCheck check;
    const auto error = [&](FfdPath path, double& position_error, double& normal_error) {
        const auto p = static_cast<std::size_t>(path);
        for (std::uint32_t v = 0; v < kProbeVertices; ++v) {
            for (int c = 0; c < 3; ++c) {
                position_error = std::max(
                    position_error,
                    std::abs(double(positions[p][v][c]) - double(positions[0][v][c])) / diagonal);
                normal_error = std::max(normal_error, std::abs(double(deformed_normals[p][v][c]) -
                                                               double(deformed_normals[0][v][c])));
            }
        }
    };
    error(FfdPath::texture, check.texture_position_error, check.texture_normal_error);
    error(FfdPath::buffer, check.buffer_position_error, check.buffer_normal_error);
    check.texture_eligible =
        std::max(check.texture_position_error, check.texture_normal_error) <= check.tolerance;
    check.buffer_eligible =
        std::max(check.buffer_position_error, check.buffer_normal_error) <= check.tolerance;

    Vector<double> times[kFfdPathCount];
    for (int round = 0; round < kTimingRounds; ++round) {
        for (int p = 0; p < kFfdPathCount; ++p) {
            r.path = static_cast<FfdPath>(p);
            const auto start = std::chrono::steady_clock::now();
            Status status = run_vertex_stage(*mesh, &*deformer, Deformation::lattice, all, true);
            times[p].push_back(milliseconds_since(start));
            if (!status) {
                r.path = active;
                return status;
            }
        }
    }
    r.path = active;
    for (int p = 0; p < kFfdPathCount; ++p) {
        check.milliseconds[p] = *std::min_element(times[p].begin(), times[p].end());
    }
    check.fastest_eligible = FfdPath::uniform;
    for (const FfdPath candidate : {FfdPath::texture, FfdPath::buffer}) {
        const bool eligible =
            candidate == FfdPath::texture ? check.texture_eligible : check.buffer_eligible;
        if (eligible && check.milliseconds[static_cast<int>(candidate)] <
                            check.milliseconds[static_cast<int>(check.fastest_eligible)]) {
            check.fastest_eligible = candidate;
        }
    }
    r.check = check;
    return check;
}

}  // namespace latticeskin::gl
