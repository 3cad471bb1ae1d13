// Steady-state frames of a controller stack allocate nothing: this program counts every call of
// the global operator new (tests/support/allocation_counter.cpp) around 200 frames of a full
// stack.
#include <cstdlib>
#include <memory>
#include <vector>

#include <doctest/doctest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <latticeskin/control/dmffd.h>
#include <latticeskin/control/fem.h>
#include <latticeskin/control/fem_builder.h>
#include <latticeskin/control/mass_spring.h>
#include <latticeskin/control/rbf.h>
#include <latticeskin/offline/dmffd_builder.h>
#include <latticeskin/offline/fem_body_builder.h>
#include <latticeskin/offline/rbf_builder.h>

#include "allocation_counter.h"
#include "control_fixtures.h"

using namespace latticeskin;

TEST_CASE("the counter sees allocations") {
    const long before = test::allocation_count();
    auto p = std::make_unique<std::vector<int>>(100);
    CHECK(test::allocation_count() - before == 2);
}

TEST_CASE("steady-state frames of a driven lattice + jiggle + RBF + DMFFD stack allocate nothing") {
    const lattice::Lattice lattice =
        test::box_lattice({{0.0, 0.0, 0.0}, {1.0, 2.0, 1.0}}, {6, 8, 6});
    const lattice::LatticeDims& d = lattice.dims();
    const long before_setup = test::allocation_count();
    control::ControllerStack stack(lattice);
    control::MassSpringController* jiggle_ptr = test::push_driven_jiggle(stack, lattice);

    Result<control::RbfInterpolation> rbf = offline::build_rbf_interpolation(lattice);
    REQUIRE(rbf.ok());
    auto bend = std::make_unique<control::RbfController>(
        std::make_shared<const control::RbfInterpolation>(std::move(rbf).value()),
        control::TargetMode::positions);
    control::RbfController* bend_ptr = bend.get();
    REQUIRE(stack.push(std::move(bend)).ok());

    std::vector<lattice::Embedding> handles;
    for (std::uint32_t i = 0; i < 20; ++i)
        handles.push_back({i * 7 % d.cell_count(), {0.25f, 0.5f, 0.75f}});
    Result<control::DmffdSolver> solver =
        offline::build_dmffd_solver(d, std::span<const lattice::Embedding>(handles));
    REQUIRE(solver.ok());
    auto drag = std::make_unique<control::DmffdController>(
        std::make_shared<const control::DmffdSolver>(std::move(solver).value()),
        control::TargetMode::displacements);
    const std::vector<glm::vec3> pull(handles.size(), glm::vec3(0.0f, 0.05f, 0.0f));
    REQUIRE(drag->set_targets(pull).ok());
    REQUIRE(stack.push(std::move(drag)).ok());

    std::vector<glm::vec3> out(d.point_count());
    CHECK(test::allocation_count() - before_setup >
          20);  // the library's own allocations are counted
    const lattice::Aabb box = lattice.control_bounds();
    long during = 0;
    for (int frame = 0; frame < 200; ++frame) {
        const long before = test::allocation_count();
        const float t = float(frame) / 60.0f;
        const glm::mat4 joint =
            glm::rotate(glm::mat4(1.0f), 0.5f * std::sin(3.0f * t), glm::vec3(0.0f, 1.0f, 0.0f));
        REQUIRE(control::bend_targets(bend_ptr->interpolation(), box, 0.8 * std::sin(2.0 * t),
                                      bend_ptr->targets())
                    .ok());
        for (glm::dvec3& f : jiggle_ptr->external_forces())
            f = glm::dvec3(0.0, 0.0, frame < 30 ? 1.0 : 0.0);
        const Status status = stack.update({1.0 / 60, std::span<const glm::mat4>(&joint, 1)}, out);
        const long after = test::allocation_count();
        REQUIRE(status.ok());
        during += after - before;
    }
    CHECK(during == 0);
    CHECK(jiggle_ptr->steps_taken() > 0);
}

TEST_CASE("steady-state frames of a driven lattice + FEM stack allocate nothing") {
    const lattice::Lattice lattice =
        test::box_lattice({{-0.1, -0.1, -0.1}, {1.1, 0.4, 0.4}}, {7, 4, 4});
    // A bar's surface, voxelised; the nodes at x = 0 follow the driven lattice.
    const std::vector<glm::vec3> corners = {{0, 0, 0},       {1, 0, 0},      {1, 0.3f, 0},
                                            {0, 0.3f, 0},    {0, 0, 0.3f},   {1, 0, 0.3f},
                                            {1, 0.3f, 0.3f}, {0, 0.3f, 0.3f}};
    const std::vector<std::uint32_t> faces = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                              3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
    Result<control::TetMesh> mesh = control::voxel_tetrahedra(corners, faces, {0.08, 10000});
    REQUIRE(mesh.ok());
    std::vector<std::uint32_t> pinned;
    for (std::uint32_t i = 0; i < mesh->nodes.size(); ++i)
        if (mesh->nodes[i].x == 0.0) pinned.push_back(i);
    Result<control::FemBody> body =
        offline::build_fem_body(lattice, mesh->nodes, mesh->tetrahedra, pinned);
    REQUIRE(body.ok());
    control::ControllerStack stack(lattice);
    REQUIRE(stack.push(std::make_unique<test::RigidJointController>(lattice)).ok());
    auto fem = std::make_unique<control::FemController>(
        std::make_shared<const control::FemBody>(std::move(body).value()));
    control::FemController* fem_ptr = fem.get();
    REQUIRE(stack.push(std::move(fem)).ok());
    std::vector<glm::vec3> out(lattice.dims().point_count());
    long during = 0;
    for (int frame = 0; frame < 60; ++frame) {
        const glm::mat4 joint = glm::rotate(glm::mat4(1.0f), 0.5f * std::sin(0.1f * frame),
                                            glm::vec3(0.0f, 0.0f, 1.0f));
        const long before = test::allocation_count();
        const Status status = stack.update({1.0 / 60, std::span<const glm::mat4>(&joint, 1)}, out);
        during += test::allocation_count() - before;
        REQUIRE(status.ok());
    }
    CHECK(during == 0);
    CHECK(fem_ptr->simulation().steps_taken() == 120);
}
