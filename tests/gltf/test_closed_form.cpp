// A skinned glTF written by the tests themselves, whose deformation is known in closed form,
// through every container: GLB, .gltf with a data URI, .gltf with an external .bin.
#include <doctest/doctest.h>

#include <fstream>
#include <memory>

#include <latticeskin/anim/instance.h>
#include <latticeskin/gltf/writer.h>

#include "models.h"
#include "raw_gltf.h"

using namespace latticeskin;

namespace {

void check_bends_in_closed_form(const anim::Model& imported) {
    REQUIRE(imported.validate().ok());
    const auto model = std::make_shared<const anim::Model>(imported);
    anim::ModelInstance instance(model);
    const std::optional<std::uint32_t> bend = model->find_clip("bend");
    REQUIRE(bend);
    std::vector<glm::vec3> positions(3), normals(3);
    for (const float time : {0.0f, 0.25f, 0.5f, 1.0f, 3.0f}) {
        REQUIRE(instance.animator().play(*bend, anim::WrapMode::clamp, 1.0f, time).ok());
        instance.evaluate();
        REQUIRE(instance.deform(0, 0, positions, normals).ok());
        const test::ArmPose expected = test::bending_arm_at(90.0f * std::min(time, 1.0f));
        for (int v = 0; v < 3; ++v) {
            INFO("time ", time, " vertex ", v);
            CHECK(glm::length(positions[std::size_t(v)] - expected.positions[std::size_t(v)]) <
                  1e-5f);
            CHECK(glm::length(normals[std::size_t(v)] - expected.normals[std::size_t(v)]) < 1e-5f);
        }
    }
    // The elbow's world matrix: its origin stays at (0,1,0), its x axis turns to +y at t = 1.
    const glm::mat4& elbow = instance.model_matrices()[1];
    CHECK(glm::length(glm::vec3(elbow[3]) - glm::vec3(0, 1, 0)) < 1e-6f);
    CHECK(glm::length(glm::vec3(elbow[0]) - glm::vec3(0, 1, 0)) < 1e-6f);
}

}  // namespace

TEST_CASE("a two-joint arm bent 90 degrees matches the closed form, from GLB and embedded .gltf") {
    const anim::Model arm = test::bending_arm();
    for (const gltf::Container container : {gltf::Container::glb, gltf::Container::gltf_embedded}) {
        const Result<latticeskin::Vector<std::uint8_t>> bytes = gltf::write_model(arm, container);
        REQUIRE_MESSAGE(bytes.ok(), bytes.status().message());
        const test::Imported imported = test::import_bytes(*bytes, "arm");
        REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
        CHECK(imported.warnings.empty());
        check_bends_in_closed_form(*imported.model);
    }
}

TEST_CASE("the same arm from files: .glb, and .gltf with an external buffer") {
    test::TemporaryFolder folder;
    const anim::Model arm = test::bending_arm();
    REQUIRE(gltf::write_model_file(arm, folder.path / "arm.glb").ok());
    REQUIRE(gltf::write_model_file(arm, folder.path / "arm.gltf", true).ok());
    CHECK(std::filesystem::exists(folder.path / "arm.bin"));
    for (const char* name : {"arm.glb", "arm.gltf"}) {
        const Result<anim::Model> imported = gltf::import_file(folder.path / name);
        REQUIRE_MESSAGE(imported.ok(), imported.status().message());
        check_bends_in_closed_form(*imported);
    }
    // The glTF form really refers to the .bin: without it, the file is refused.
    std::filesystem::remove(folder.path / "arm.bin");
    const Result<anim::Model> missing = gltf::import_file(folder.path / "arm.gltf");
    CHECK(missing.status().message() == "arm.gltf: buffers[0]: file \"arm.bin\" not found");
}

TEST_CASE("an unreadable path is refused with its name") {
    const Result<anim::Model> missing = gltf::import_file("/nonexistent/folder/model.glb");
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.status().message().starts_with("model.glb: cannot read: "));
    CHECK(missing.status().code() == StatusCode::io_error);
}
