// The controller stack: order, errors, and a driven lattice with jiggle and direct manipulation.
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/control/dmffd.h>
#include <latticeskin/control/mass_spring.h>
#include <latticeskin/control/rbf.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/offline/dmffd_builder.h>

#include "control_fixtures.h"

using namespace latticeskin;

namespace {

// Adds a constant offset: a controller whose effect is easy to see in the stack's output.
class Offset final : public control::Controller {
public:
    Offset(const lattice::LatticeDims& dims, glm::vec3 offset) : dims_(dims), offset_(offset) {}
    const lattice::LatticeDims& dims() const override { return dims_; }
    Status update(const control::ControlFrame& frame,
                  std::span<glm::vec3> control_points) override {
        LATTICESKIN_RETURN_IF_ERROR(control::check_frame("offset", dims_, frame, control_points));
        for (glm::vec3& p : control_points)
            p = p * scale_ + offset_;
        return {};
    }
    float scale_ = 1.0f;

private:
    lattice::LatticeDims dims_;
    glm::vec3 offset_;
};

}  // namespace

TEST_CASE("the stack starts from the rest points and runs its controllers bottom to top") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}}, {4, 4, 4});
    control::ControllerStack stack(lattice);
    latticeskin::Vector<glm::vec3> out(lattice.dims().point_count(), glm::vec3(7.0f));
    REQUIRE(stack.update({1.0 / 60}, out).ok());
    CHECK(out == lattice.rest_points_float());

    auto scale = std::make_unique<Offset>(lattice.dims(), glm::vec3(0.0f));
    scale->scale_ = 2.0f;
    REQUIRE(stack.push(std::move(scale)).ok());
    REQUIRE(stack.push(std::make_unique<Offset>(lattice.dims(), glm::vec3(1.0f, 0.0f, 0.0f))).ok());
    REQUIRE(stack.update({1.0 / 60}, out).ok());
    CHECK(stack.size() == 2);
    const latticeskin::Vector<glm::vec3> rest = lattice.rest_points_float();
    for (std::size_t i = 0; i < out.size(); ++i)
        CHECK(out[i] == rest[i] * 2.0f + glm::vec3(1.0f, 0.0f, 0.0f));  // scaled, then moved

    CHECK(stack.push(latticeskin::UniquePtr<control::Controller>()).message() ==
          "controller stack: null controller");
    CHECK(stack.push(std::make_unique<Offset>(lattice::LatticeDims{4, 4, 5}, glm::vec3(0.0f)))
              .message() ==
          "controller stack: controller 2 is for a 4x4x5 lattice, the stack's is 4x4x4");
    latticeskin::Vector<glm::vec3> short_buffer(10);
    CHECK(stack.update({1.0 / 60}, short_buffer).message() ==
          "controller stack: 10 control points given, the 4x4x4 lattice has 64");
    CHECK(!stack.update({-1.0}, out).ok());
    CHECK(!stack.update({NAN}, out).ok());

    // A failing controller is named by its place in the stack.
    REQUIRE(stack.push(std::make_unique<test::RigidJointController>(lattice)).ok());
    CHECK(stack.update({1.0 / 60}, out).message() ==
          "controller stack[2]: rigid joint: no joint matrices");
}

TEST_CASE("a driven lattice with jiggle and direct manipulation on top") {
    std::mt19937_64 rng(61);
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 2.0, 1.0}}, {6, 8, 6});
    const lattice::LatticeDims& d = lattice.dims();
    control::ControllerStack stack(lattice);
    control::MassSpringController* jiggle_ptr = test::push_driven_jiggle(stack, lattice);

    // Three handles on the surface, held where the user dropped them.
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    latticeskin::Vector<lattice::Embedding> handles;
    for (int i = 0; i < 3; ++i)
        handles.push_back(
            {static_cast<std::uint32_t>(rng() % d.cell_count()), {unit(rng), unit(rng), 1.0f}});
    Result<control::DmffdSolver> solver =
        offline::build_dmffd_solver(d, std::span<const lattice::Embedding>(handles));
    REQUIRE(solver.ok());
    auto drag = std::make_unique<control::DmffdController>(
        std::make_shared<const control::DmffdSolver>(std::move(solver).value()),
        control::TargetMode::positions);
    latticeskin::Vector<glm::vec3> targets;
    for (const lattice::Embedding& e : handles)
        targets.push_back(lattice::evaluate_ffd(d, lattice.rest_points_float(), e) +
                          glm::vec3(0.0f, 0.0f, 0.1f));
    REQUIRE(drag->set_targets(targets).ok());
    REQUIRE(stack.push(std::move(drag)).ok());

    latticeskin::Vector<glm::vec3> out(d.point_count());
    double lag = 0.0;
    for (int frame = 0; frame < 120; ++frame) {
        const float t = float(frame) / 60.0f;
        const glm::mat4 joint =
            glm::translate(glm::mat4(1.0f), {0.3f * std::sin(6.0f * t), 0.0f, 0.0f});
        REQUIRE(stack.update({1.0 / 60, std::span<const glm::mat4>(&joint, 1)}, out).ok());
        // The handles sit on their targets whatever the layers below do.
        for (std::size_t i = 0; i < handles.size(); ++i)
            CHECK(glm::length(lattice::evaluate_ffd(d, out, handles[i]) - targets[i]) <= 1e-5f);
        // The jiggle layer lags behind the bone.
        const std::size_t centre = d.point_index(3, 4, 3);
        lag = std::max(lag, std::abs(jiggle_ptr->positions()[centre].x -
                                     (lattice.rest_points()[centre].x + 0.3 * std::sin(6.0 * t))));
    }
    CHECK(lag > 1e-3);
    CHECK(jiggle_ptr->steps_taken() > 0);
    stack.reset();
    CHECK(jiggle_ptr->steps_taken() == 0);
}
