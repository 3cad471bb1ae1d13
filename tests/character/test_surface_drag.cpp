// Direct manipulation (§6.3) through the code the viewer uses (manipulation/surface_drag.h): a
// scripted drag of a point of the walking walker's surface. While the animation plays, the
// grabbed point sits on its target to 1e-6 of its cell; the control points differ from an
// undragged twin instance by exactly the least-norm change for one point, dP_c = w_c r / sum w^2
// (w the point's 64 B-spline weights, r what the twin leaves between point and target), and by
// nothing outside the point's 4x4x4 block; after the drag the edit stays, clear() removes it;
// frames of the drag allocate nothing.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <glm/geometric.hpp>

#include <latticeskin/character/character.h>
#include <latticeskin/lattice/bspline.h>
#include <latticeskin/manipulation/surface_drag.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/offline/generators.h>
#include <latticeskin/procedural/creature.h>

#include "allocation_counter.h"
#include "require_ok.h"

using namespace latticeskin;

namespace {

std::shared_ptr<const character::CharacterAsset> walker() {
    Result<anim::Model> model = procedural::build_creature(procedural::walker());
    REQUIRE(model.ok());
    Result<character::CharacterAsset> asset =
        offline::build_character(std::make_shared<const anim::Model>(std::move(model).value()));
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    return std::make_shared<const character::CharacterAsset>(std::move(asset).value());
}

// The grabbed point's 64 weights and control point indices.
struct Stencil {
    double weight[64];
    std::size_t point[64];
};
Stencil stencil_of(const lattice::LatticeDims& dims, const lattice::Embedding& e) {
    double b[3][4];
    for (int a = 0; a < 3; ++a)
        lattice::bspline_basis(double(e.stu[a]), b[a]);
    const glm::uvec3 c = dims.cell_coords(e.cell);
    Stencil s;
    int n = 0;
    for (std::uint32_t k = 0; k < 4; ++k) {
        for (std::uint32_t j = 0; j < 4; ++j) {
            for (std::uint32_t i = 0; i < 4; ++i, ++n) {
                s.weight[n] = b[0][i] * b[1][j] * b[2][k];
                s.point[n] = dims.block_point(c, i, j, k);
            }
        }
    }
    return s;
}

}  // namespace

TEST_CASE("a scripted drag: the point follows its target, by the least-norm change, locally") {
    const std::shared_ptr<const character::CharacterAsset> asset = walker();
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    auto twin = test::require_ok(character::CharacterInstance::create(asset));
    for (character::CharacterInstance* i : {&instance, &twin}) {
        REQUIRE(i->animation().animator().play(0).ok());
        REQUIRE(i->update(0.1f).ok());
    }
    Result<manipulation::SurfaceDrag> attached = manipulation::SurfaceDrag::attach(instance);
    REQUIRE(attached.ok());
    manipulation::SurfaceDrag& drag = *attached;

    // A ray along -z through the middle of what the instance draws, from well in front of it.
    const lattice::AabbF bounds = instance.bounds();
    const glm::dvec3 centre = 0.5 * glm::dvec3(bounds.min + bounds.max);
    const double size = glm::length(glm::dvec3(bounds.max - bounds.min));
    manipulation::Ray ray{centre + glm::dvec3(0.0, 0.05 * size, 2.0 * size), {0.0, 0.0, -1.0}};
    const Result<bool> began = drag.begin(ray);
    REQUIRE(began.ok());
    REQUIRE(*began);
    const manipulation::SurfacePick pick = drag.grabbed();
    const double cell = drag.grabbed_cell_size();
    // The grabbed point is Eq. 1 of the rest point under the hit: next to the flat triangle's hit.
    CHECK(glm::length(drag.grabbed_position() - pick.hit) < 0.1 * cell);
    CHECK(glm::length(glm::dvec3(drag.target()) - drag.grabbed_position()) < 1e-6 * cell);
    MESSAGE("grabbed mesh instance " << pick.mesh_instance << " triangle " << pick.triangle
                                     << " at distance " << pick.distance << "; cell size " << cell);

    const std::uint32_t sl = pick.skeleton_lattice;
    const lattice::LatticeDims& dims = asset->skeleton_lattices()[sl].lattice.dims();
    const Stencil stencil = stencil_of(dims, pick.embedding);
    double sum_squares = 0.0;
    std::vector<std::uint8_t> in_block(dims.point_count(), 0);
    for (int n = 0; n < 64; ++n) {
        sum_squares += stencil.weight[n] * stencil.weight[n];
        in_block[stencil.point[n]] = 1;
    }

    // Ten frames of animation, the mouse moving the target across the view by 0.8 cells.
    const glm::dvec3 sweep = 0.8 * cell * glm::normalize(glm::dvec3(1.0, 0.6, 0.0));
    const glm::dvec3 start = drag.grabbed_position();
    double worst_reach = 0.0, worst_least_norm = 0.0;
    bool outside_block_moved = false;
    const long allocations = test::allocation_count();
    for (int frame = 1; frame <= 10; ++frame) {
        manipulation::Ray moved = ray;
        moved.origin += (frame / 10.0) * sweep;
        REQUIRE(drag.drag_to(moved).ok());
        REQUIRE(instance.update(1.0f / 30.0f).ok());
        REQUIRE(twin.update(1.0f / 30.0f).ok());
        worst_reach = std::max(
            worst_reach, glm::length(drag.grabbed_position() - glm::dvec3(drag.target())) / cell);

        const std::span<const glm::vec3> dragged = instance.control_points(sl);
        const std::span<const glm::vec3> reference = twin.control_points(sl);
        glm::dvec3 reached(0.0);
        for (int n = 0; n < 64; ++n)
            reached += stencil.weight[n] * glm::dvec3(reference[stencil.point[n]]);
        const glm::dvec3 r = glm::dvec3(drag.target()) - reached;
        for (int n = 0; n < 64; ++n) {
            const glm::dvec3 expected = stencil.weight[n] / sum_squares * r;
            const glm::dvec3 got =
                glm::dvec3(dragged[stencil.point[n]]) - glm::dvec3(reference[stencil.point[n]]);
            worst_least_norm = std::max(worst_least_norm, glm::length(got - expected) / cell);
        }
        for (std::size_t p = 0; p < dims.point_count(); ++p)
            outside_block_moved =
                outside_block_moved || (!in_block[p] && dragged[p] != reference[p]);
    }
    CHECK(test::allocation_count() == allocations);
    CHECK(worst_reach < 1e-6);
    // Control points are float: their differences are good to a few ulps of their coordinates.
    double largest = 0.0;
    for (const glm::vec3& p : instance.control_points(sl))
        largest = std::max(
            {largest, double(std::abs(p.x)), double(std::abs(p.y)), double(std::abs(p.z))});
    const double float_resolution = 4.0 * std::numeric_limits<float>::epsilon() * largest / cell;
    CHECK(worst_least_norm < float_resolution);
    CHECK_FALSE(outside_block_moved);
    // The target did move (with the mouse, not with the animation).
    CHECK(glm::length(glm::dvec3(drag.target()) - start - sweep) < 1e-6 * cell);
    MESSAGE("target reached to " << worst_reach << " cells; least-norm change to "
                                 << worst_least_norm << " cells (float resolution "
                                 << float_resolution << ")");

    // Released, the edit stays: the dragged instance keeps its last change over the twin's.
    std::vector<glm::vec3> last_change(dims.point_count());
    for (std::size_t p = 0; p < dims.point_count(); ++p)
        last_change[p] = instance.control_points(sl)[p] - twin.control_points(sl)[p];
    drag.end();
    CHECK_FALSE(drag.dragging());
    REQUIRE(instance.update(1.0f / 30.0f).ok());
    REQUIRE(twin.update(1.0f / 30.0f).ok());
    double worst_edit = 0.0;
    for (std::size_t p = 0; p < dims.point_count(); ++p) {
        const glm::vec3 change = instance.control_points(sl)[p] - twin.control_points(sl)[p];
        worst_edit = std::max(worst_edit, double(glm::length(change - last_change[p])) / cell);
    }
    CHECK(worst_edit < float_resolution);
    drag.clear();
    REQUIRE(instance.update(1.0f / 30.0f).ok());
    REQUIRE(twin.update(1.0f / 30.0f).ok());
    bool same = true;
    for (std::size_t p = 0; p < dims.point_count(); ++p)
        same = same && instance.control_points(sl)[p] == twin.control_points(sl)[p];
    CHECK(same);

    // A ray past the character grabs nothing; a ray without a direction is refused.
    const Result<bool> missed =
        drag.begin({centre + glm::dvec3(4.0 * size, 0.0, 2.0 * size), {0.0, 0.0, -1.0}});
    REQUIRE(missed.ok());
    CHECK_FALSE(*missed);
    CHECK_FALSE(drag.begin({centre, glm::dvec3(0.0)}).ok());
    CHECK_FALSE(drag.drag_to(ray).ok());
}

TEST_CASE("a drag across the seam of a wrapping lattice: the walker in a cylinder lattice") {
    // The cylinder around the walker's body along y; its seam (angle 0) faces +x, where the ray
    // comes from, so the grabbed point's block wraps.
    Result<anim::Model> model = procedural::build_creature(procedural::walker());
    REQUIRE(model.ok());
    Result<lattice::Lattice> cylinder =
        offline::make_cylinder_lattice({5, 12, 8}, {{0.0, -0.2, 0.0}, {0.0, 2.2, 0.0}, 0.4, 1.2});
    REQUIRE_MESSAGE(cylinder.ok(), cylinder.status().message());
    Result<character::CharacterAsset> built = offline::build_character_with_lattice(
        std::make_shared<const anim::Model>(std::move(model).value()), *cylinder);
    REQUIRE_MESSAGE(built.ok(), built.status().message());
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    auto instance = test::require_ok(character::CharacterInstance::create(asset));
    REQUIRE(instance.animation().animator().play(0).ok());
    REQUIRE(instance.update(0.1f).ok());
    Result<manipulation::SurfaceDrag> attached = manipulation::SurfaceDrag::attach(instance);
    REQUIRE(attached.ok());
    manipulation::SurfaceDrag& drag = *attached;

    // Every hit along a vertical line on the +x side, until one grabs a point whose block wraps.
    const lattice::LatticeDims& dims = asset->skeleton_lattices()[0].lattice.dims();
    bool grabbed = false;
    for (double y = 0.6; y < 1.8 && !grabbed; y += 0.02) {
        for (double z = -0.2; z <= 0.2 && !grabbed; z += 0.05) {
            const Result<bool> began = drag.begin({{3.0, y, z}, {-1.0, 0.0, 0.0}});
            REQUIRE(began.ok());
            grabbed = *began && dims.block_wraps(dims.cell_coords(drag.grabbed().embedding.cell));
        }
    }
    REQUIRE(grabbed);
    const double cell = drag.grabbed_cell_size();
    const glm::dvec3 start = drag.grabbed_position();
    double worst = 0.0;
    for (int frame = 1; frame <= 5; ++frame) {
        REQUIRE(drag.set_target(glm::vec3(start + 0.1 * frame * cell * glm::dvec3(0.3, 1.0, 0.5)))
                    .ok());
        REQUIRE(instance.update(1.0f / 30.0f).ok());
        worst = std::max(worst,
                         glm::length(drag.grabbed_position() - glm::dvec3(drag.target())) / cell);
    }
    CHECK(worst < 1e-6);
    MESSAGE("across the seam: target reached to " << worst << " cells");
}
