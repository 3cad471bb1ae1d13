#include "latticeskin/scenarios/table1.h"

#include <vector>

#include "latticeskin/offline/refine_mesh_builder.h"
#include "latticeskin/scenarios/bend.h"
#include "latticeskin/scenarios/shapes.h"

namespace latticeskin::scenarios {

refine::RefineOptions table1_options() {
    refine::RefineOptions options;
    options.threshold = 3e-4;
    options.max_depth = 2;
    return options;
}

Result<std::vector<Table1Row>> run_table1(const refine::RefineOptions& options) {
    struct Model {
        const char* name;
        TriangleMesh mesh;
    };
    const Model models[] = {
        {"cube", make_box(glm::dvec3(-1.0), glm::dvec3(1.0))},
        {"bookcase", make_bookcase()},
        {"sphere", make_uv_sphere(1.0, 64, 32)},
    };
    std::vector<Table1Row> rows;
    for (const Model& model : models) {
        Result<lattice::Lattice> lattice = fit_box_lattice(model.mesh.bounds(), {5, 8, 5}, 0.02);
        if (!lattice) return lattice.status();
        Result<refine::RefineMesh> mesh =
            offline::build_refine_mesh(*lattice, model.mesh.input(), model.name);
        if (!mesh) return mesh.status();
        refine::RefineOptions model_options = options;
        if (model_options.triangle_budget == 0)
            model_options.triangle_budget = 64 * mesh->triangle_count();
        Result<refine::RefineInstance> instance =
            refine::RefineInstance::create(*mesh, model_options);
        if (!instance) return instance.status();

        const std::span<const glm::dvec3> rest = lattice->rest_points();
        std::vector<glm::vec3> points(rest.size());
        for (std::size_t i = 0; i < rest.size(); ++i)
            points[i] = glm::vec3(rest[i]);
        LATTICESKIN_RETURN_IF_ERROR(instance->update(points));
        Table1Row row{model.name, instance->triangle_count(), 0};

        const lattice::Aabb& region = lattice->region_bounds();
        Bend bend;
        bend.along = 1;
        bend.toward = 0;
        bend.angle = 1.5707963267948966;
        bend.begin = region.min.y;
        bend.end = region.max.y;
        bend.pivot = 0.5 * (region.min.x + region.max.x);
        bend_points(bend, rest, points);
        LATTICESKIN_RETURN_IF_ERROR(instance->update(points));
        row.deformed = instance->triangle_count();
        rows.push_back(row);
    }
    return rows;
}

}  // namespace latticeskin::scenarios
