// The RBF bend of the refinement experiment (Table 1): the 12-triangle cube and the
// 108-triangle bookcase, each in a 5x8x5 box lattice whose 8 corners an RbfController (Eq. 3
// with the affine term) moves along the y bend of bend_targets, turning by up to a quarter turn
// and back over one loop; every other control point follows the interpolant. The refinement
// (Table 1's options) splits the flat faces where they curve, and the GPU draws the refined
// output with the FFD program.
#include <chrono>
#include <cmath>
#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/control/controller.h"
#include "latticeskin/control/rbf.h"
#include "latticeskin/demo/scene.h"
#include "latticeskin/gl/lattice_mesh.h"
#include "latticeskin/offline/rbf_builder.h"
#include "latticeskin/offline/refine_mesh_builder.h"
#include "latticeskin/refine/refine_instance.h"
#include "latticeskin/refine/refine_mesh.h"
#include "latticeskin/scenarios/bend.h"
#include "latticeskin/scenarios/shapes.h"
#include "latticeskin/scenarios/table1.h"

namespace latticeskin::demo {

namespace {

constexpr double kLoopSeconds = 3.0;
constexpr double kQuarterTurn = 1.5707963267948966;
constexpr lattice::LatticeDims kDims{5, 8, 5};

// A two-tone checker, so the texture follows the deformation visibly.
Vector<std::uint8_t> checker(int size, int squares) {
    Vector<std::uint8_t> rgba(static_cast<std::size_t>(size * size) * 4u);
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            const bool dark = ((x * squares / size) + (y * squares / size)) % 2 == 0;
            std::uint8_t* p = &rgba[static_cast<std::size_t>(y * size + x) * 4u];
            p[0] = dark ? 170 : 245;
            p[1] = dark ? 170 : 240;
            p[2] = dark ? 180 : 230;
            p[3] = 255;
        }
    }
    return rgba;
}

struct BendObject {
    const char* name = "";
    std::unique_ptr<lattice::Lattice> lattice;  // the refine mesh points to it
    std::unique_ptr<refine::RefineMesh> mesh;   // the refinement points to it
    std::unique_ptr<refine::RefineInstance> refinement;
    std::unique_ptr<control::ControllerStack> stack;
    control::RbfController* rbf = nullptr;  // owned by the stack
    Vector<glm::vec3> control_points;
    Vector<glm::vec3> deformed;  // scratch for bounds()
    gl::DeformerBuffers deformer;
    gl::LatticeMesh gpu;
    glm::mat4 model{1.0f};
    glm::vec4 color{1.0f};
    std::uint32_t rest_triangles = 0;
};

Result<std::unique_ptr<BendObject>> make_object(gl::Renderer& renderer, const char* name,
                                                const scenarios::TriangleMesh& source,
                                                const glm::vec3& translation,
                                                const glm::vec4& color) {
    Result<lattice::Lattice> lattice = scenarios::fit_box_lattice(source.bounds(), kDims, 0.02);
    if (!lattice) return lattice.status();
    auto owned_lattice = std::make_unique<lattice::Lattice>(std::move(lattice).value());
    Result<refine::RefineMesh> mesh =
        offline::build_refine_mesh(*owned_lattice, source.input(), name);
    if (!mesh) return mesh.status();
    auto owned_mesh = std::make_unique<refine::RefineMesh>(std::move(mesh).value());
    refine::RefineOptions options = scenarios::table1_options();
    options.triangle_budget = 64 * owned_mesh->triangle_count();
    Result<refine::RefineInstance> refinement =
        refine::RefineInstance::create(*owned_mesh, options);
    if (!refinement) return refinement.status();
    Result<control::RbfInterpolation> rbf = offline::build_rbf_interpolation(*owned_lattice);
    if (!rbf) return rbf.status();
    auto stack = std::make_unique<control::ControllerStack>(*owned_lattice);
    auto controller = std::make_unique<control::RbfController>(
        std::make_shared<const control::RbfInterpolation>(std::move(rbf).value()),
        control::TargetMode::positions);
    control::RbfController* rbf_controller = controller.get();
    LATTICESKIN_RETURN_IF_ERROR(stack->push(std::move(controller)));
    const gl::LatticeShape shape{static_cast<int>(kDims.nx), static_cast<int>(kDims.ny),
                                 static_cast<int>(kDims.nz)};
    Result<gl::DeformerBuffers> deformer = renderer.create_deformer(shape, 0);
    if (!deformer) return deformer.status();
    Result<gl::LatticeMesh> gpu =
        gl::LatticeMesh::create(renderer, shape, refinement->base_vertex_count(),
                                refinement->vertex_capacity(), refinement->capacity().triangles);
    if (!gpu) return gpu.status();
    auto object = std::unique_ptr<BendObject>(
        new BendObject{name,
                       std::move(owned_lattice),
                       std::move(owned_mesh),
                       std::make_unique<refine::RefineInstance>(std::move(refinement).value()),
                       std::move(stack),
                       rbf_controller,
                       {},
                       {},
                       std::move(deformer).value(),
                       std::move(gpu).value(),
                       glm::translate(glm::mat4(1.0f), translation),
                       color,
                       0});
    object->control_points = object->lattice->rest_points_float();
    object->deformed.resize(object->refinement->vertex_capacity());
    object->rest_triangles = object->mesh->triangle_count();
    return object;
}

class BendScene final : public Scene {
public:
    static Result<std::unique_ptr<Scene>> create(gl::Renderer& renderer) {
        auto scene = std::unique_ptr<BendScene>(new BendScene());
        const Vector<std::uint8_t> texels = checker(64, 8);
        Result<gl::Texture2D> texture = renderer.create_texture(64, 64, texels);
        if (!texture) return texture.status();
        scene->texture_ = std::make_unique<gl::Texture2D>(std::move(texture).value());
        // The cube (2 units, centred) stands left of the bookcase (1 x 2 x 0.35, its lower front
        // corner at the origin); both bend toward +x, so the cube leans toward the bookcase.
        Result<std::unique_ptr<BendObject>> cube =
            make_object(renderer, "cube", scenarios::make_box(glm::dvec3(-1.0), glm::dvec3(1.0)),
                        glm::vec3(-2.1f, 1.0f, 0.0f), glm::vec4(1.0f, 0.3424f, 0.1706f, 1.0f));
        if (!cube) return cube.status();
        scene->objects_.push_back(std::move(cube).value());
        Result<std::unique_ptr<BendObject>> bookcase =
            make_object(renderer, "bookcase", scenarios::make_bookcase(),
                        glm::vec3(0.9f, 0.0f, -0.175f), glm::vec4(0.6921f, 0.3931f, 0.1706f, 1.0f));
        if (!bookcase) return bookcase.status();
        scene->objects_.push_back(std::move(bookcase).value());
        LATTICESKIN_RETURN_IF_ERROR(scene->update(0.0, 0.0));
        return std::unique_ptr<Scene>(std::move(scene));
    }

    std::string description() const override {
        std::string objects;
        for (const std::unique_ptr<BendObject>& o : objects_)
            objects += format("%s %s (%u triangles)", objects.empty() ? "" : ",", o->name,
                              o->rest_triangles);
        return format(
            "RBF bend (Table 1):%s, each in a %ux%ux%u lattice whose corners an RBF controller "
            "(Eq. 3, affine term) bends along y by up to a quarter turn; refinement threshold %g, "
            "depth %u",
            objects.c_str(), kDims.nx, kDims.ny, kDims.nz, scenarios::table1_options().threshold,
            scenarios::table1_options().max_depth);
    }

    std::uint32_t animation_count() const override { return 1; }
    std::string animation_name(std::uint32_t) const override { return "bend"; }
    std::uint32_t animation() const override { return 0; }
    Status select_animation(std::uint32_t animation) override {
        if (animation == 0) return {};
        return invalid_argument(
            format("animation %u: the bend scene has one animation", animation));
    }
    double duration() const override { return kLoopSeconds; }

    Status update(double time, double dt) override {
        const double phase = 2.0 * 3.141592653589793 * time / kLoopSeconds;
        const double angle = kQuarterTurn * 0.5 * (1.0 - std::cos(phase));
        refinement_seconds_ = 0.0;
        for (const std::unique_ptr<BendObject>& o : objects_) {
            LATTICESKIN_RETURN_IF_ERROR(control::bend_targets(
                o->rbf->interpolation(), o->lattice->control_bounds(), angle, o->rbf->targets()));
            LATTICESKIN_RETURN_IF_ERROR(o->stack->update({dt, {}}, o->control_points));
            const auto refine_start = std::chrono::steady_clock::now();
            LATTICESKIN_RETURN_IF_ERROR(o->refinement->update(o->control_points));
            refinement_seconds_ +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - refine_start)
                    .count();
            LATTICESKIN_RETURN_IF_ERROR(
                o->gpu.update(o->refinement->mesh().corners(), o->refinement->added_vertices(),
                              o->refinement->dirty_vertex_ranges(), o->refinement->indices(),
                              o->refinement->dirty_index_ranges()));
            LATTICESKIN_RETURN_IF_ERROR(o->deformer.set_control_points(o->control_points));
        }
        return {};
    }

    void reset() override {
        for (const std::unique_ptr<BendObject>& o : objects_)
            o->stack->reset();
    }

    lattice::AabbF bounds() override {
        lattice::AabbF bounds;
        for (const std::unique_ptr<BendObject>& o : objects_) {
            const std::span<glm::vec3> positions =
                std::span(o->deformed).first(o->refinement->vertex_count());
            if (!refine::deform_output(*o->refinement, o->control_points, positions).ok()) {
                continue;
            }
            for (const glm::vec3& p : positions)
                bounds.extend(glm::vec3(o->model * glm::vec4(p, 1.0f)));
        }
        return bounds;
    }

    SceneStats stats() const override {
        SceneStats stats;
        for (const std::unique_ptr<BendObject>& o : objects_) {
            stats.vertices += o->gpu.vertex_count();
            stats.lattice_triangles += o->gpu.triangles(gl::Deformation::lattice);
            stats.draw_calls += o->gpu.draw_calls();
        }
        stats.refinement_seconds = refinement_seconds_;
        return stats;
    }

    Status draw(gl::Renderer& renderer, const gl::Camera& camera,
                const SceneDraw& options) override {
        for (const std::unique_ptr<BendObject>& o : objects_) {
            gl::DrawOptions draw;
            draw.model = o->model;
            draw.base_color = o->color;
            draw.base_color_texture = texture_.get();
            draw.light_direction = options.light_direction;
            draw.wireframe = options.wireframe;
            LATTICESKIN_RETURN_IF_ERROR(
                renderer.draw(o->gpu.buffers(), &o->deformer, camera, draw));
            if (options.cage) {
                LATTICESKIN_RETURN_IF_ERROR(renderer.draw_cage(
                    o->deformer, camera, o->model, glm::vec4(0.1005f, 0.6038f, 1.0f, 1.0f)));
            }
        }
        return {};
    }

private:
    BendScene() = default;

    std::unique_ptr<gl::Texture2D> texture_;
    Vector<std::unique_ptr<BendObject>> objects_;
    double refinement_seconds_ = 0.0;  // of the last update
};

}  // namespace

Result<std::unique_ptr<Scene>> create_bend_scene(gl::Renderer& renderer) {
    return BendScene::create(renderer);
}

}  // namespace latticeskin::demo
