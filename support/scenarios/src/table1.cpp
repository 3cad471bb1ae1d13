#include "latticeskin/scenarios/table1.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>

#include <latticeskin/control/rbf.h>

#include <latticeskin/offline/rbf_builder.h>
#include "latticeskin/offline/refine_mesh_builder.h"
#include "latticeskin/scenarios/bend.h"

namespace latticeskin::scenarios {

namespace {

constexpr PaperRow paper_rows[] = {
    {"cube", 12, 176}, {"bookcase", 108, 1368}, {"chair", 1232, 1407}, {"venus", 1396, 1718}};

// Output triangles by the tenth of [low, high] along y their rest centroid lies in.
std::array<std::int64_t, table1_bins> centroid_histogram(const refine::RefineInstance& refined,
                                                         double low, double high) {
    std::array<std::int64_t, table1_bins> bins{};
    const std::span<const std::uint32_t> indices = refined.indices();
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        const double y = (double(refined.vertex(indices[t]).rest_position.y) +
                          double(refined.vertex(indices[t + 1]).rest_position.y) +
                          double(refined.vertex(indices[t + 2]).rest_position.y)) /
                         3.0;
        const double at = high > low ? (y - low) / (high - low) * double(table1_bins) : 0.0;
        const auto bin =
            static_cast<std::size_t>(std::clamp(std::floor(at), 0.0, double(table1_bins - 1)));
        ++bins[bin];
    }
    return bins;
}

}  // namespace

refine::RefineOptions table1_options() {
    refine::RefineOptions options;
    options.threshold = 3e-4;
    options.max_depth = 2;
    return options;
}

Result<Table1Bend> bend_table1_model(const std::string& name, const TriangleMesh& mesh,
                                     const refine::RefineOptions& options) {
    const lattice::Aabb bounds = mesh.bounds();
    if (bounds.empty()) return invalid_argument(name + ": no vertices");
    Table1Bend bend;
    bend.row.model = name;
    Result<lattice::Lattice> lattice = fit_box_lattice(bounds, table1_lattice, 0.02);
    if (!lattice) return Status(lattice.status()).with_context(name + ": ");
    bend.lattice = std::make_unique<lattice::Lattice>(std::move(lattice).value());
    Result<refine::RefineMesh> refine_mesh =
        offline::build_refine_mesh(*bend.lattice, mesh.input(), name);
    if (!refine_mesh) return refine_mesh.status();
    bend.mesh = std::make_unique<refine::RefineMesh>(std::move(refine_mesh).value());
    refine::RefineOptions model_options = options;
    if (model_options.triangle_budget == 0)
        model_options.triangle_budget = 64 * bend.mesh->triangle_count();
    Result<refine::RefineInstance> refinement =
        refine::RefineInstance::create(*bend.mesh, model_options);
    if (!refinement) return Status(refinement.status()).with_context(name + ": ");
    bend.refinement = std::make_unique<refine::RefineInstance>(std::move(refinement).value());

    const Vector<glm::vec3> rest = bend.lattice->rest_points_float();
    LATTICESKIN_RETURN_IF_ERROR(bend.refinement->update(rest));
    bend.row.undeformed = bend.refinement->triangle_count();
    const std::array<std::int64_t, table1_bins> before =
        centroid_histogram(*bend.refinement, bounds.min.y, bounds.max.y);

    // The RBF on the corners: each corner moves by its bend, the rest follow Eq. 3.
    Result<control::RbfInterpolation> rbf = offline::build_rbf_interpolation(*bend.lattice);
    if (!rbf) return Status(rbf.status()).with_context(name + ": ");
    Vector<glm::dvec3> motion(rbf->interpolation_points().size());
    LATTICESKIN_RETURN_IF_ERROR(
        control::bend_targets(*rbf, bend.lattice->control_bounds(), table1_angle, motion));
    for (std::size_t i = 0; i < motion.size(); ++i)
        motion[i] -= rbf->interpolation_rest_points()[i];
    bend.bent_points = rest;
    LATTICESKIN_RETURN_IF_ERROR(rbf->displace(motion, bend.bent_points));
    LATTICESKIN_RETURN_IF_ERROR(bend.refinement->update(bend.bent_points));
    bend.row.deformed = bend.refinement->triangle_count();
    const std::array<std::int64_t, table1_bins> after =
        centroid_histogram(*bend.refinement, bounds.min.y, bounds.max.y);
    for (std::size_t b = 0; b < table1_bins; ++b)
        bend.row.added_histogram[b] = after[b] - before[b];
    return bend;
}

Result<Vector<Table1Row>> run_table1(const refine::RefineOptions& options) {
    struct Model {
        const char* name;
        TriangleMesh mesh;
    };
    const Model models[] = {
        {"cube", make_box(glm::dvec3(-1.0), glm::dvec3(1.0))},
        {"bookcase", make_bookcase()},
        {"sphere", make_uv_sphere(1.0, 64, 32)},
    };
    Vector<Table1Row> rows;
    for (const Model& model : models) {
        Result<Table1Bend> bend = bend_table1_model(model.name, model.mesh, options);
        if (!bend) return bend.status();
        rows.push_back(bend->row);
    }
    return rows;
}

std::span<const PaperRow> paper_table1() {
    return paper_rows;
}

}  // namespace latticeskin::scenarios
