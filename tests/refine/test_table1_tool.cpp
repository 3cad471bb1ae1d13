// latticeskin-table1 end to end: the built-in cube and bookcase and a user's mesh written by the
// test with the glTF writer; the JSON's shape and counts, the text beside the paper's numbers,
// Plate 1, and clear errors.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <string>

#include <nlohmann/json.hpp>

#include <latticeskin/anim/model.h>
#include <latticeskin/gltf/writer.h>
#include <latticeskin/scenarios/shapes.h>

#include "raw_gltf.h"

using namespace latticeskin;

namespace {

struct Run {
    int status = -1;
    std::string out;
    std::string err;
};

Run run_table1(const std::string& arguments, const test::TemporaryFolder& folder) {
    const std::filesystem::path err_file = folder.path / "stderr.txt";
    const std::string command =
        std::string("'") + LATTICESKIN_TABLE1 + "' " + arguments + " 2>'" + err_file.string() + "'";
    Run run;
    FILE* pipe = popen(command.c_str(), "r");
    REQUIRE(pipe != nullptr);
    char buffer[4096];
    std::size_t read = 0;
    while ((read = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0)
        run.out.append(buffer, read);
    const int status = pclose(pipe);
    run.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream err(err_file);
    run.err.assign(std::istreambuf_iterator<char>(err), std::istreambuf_iterator<char>());
    return run;
}

// A stool: a seat and four legs (60 triangles), drawn by a node placed at `translation`.
anim::Model stool(const glm::vec3& translation) {
    scenarios::TriangleMesh shape =
        scenarios::make_box(glm::dvec3(-0.5, 0.9, -0.5), glm::dvec3(0.5, 1.0, 0.5));
    for (const double x : {-0.45, 0.35})
        for (const double z : {-0.45, 0.35})
            shape.append(
                scenarios::make_box(glm::dvec3(x, 0.0, z), glm::dvec3(x + 0.1, 0.9, z + 0.1)));
    anim::Model model;
    anim::Transform place;
    place.translation = translation;
    model.skeleton.add_joint("stool", -1, place);
    anim::Primitive primitive;
    primitive.positions = shape.positions;
    primitive.normals = shape.normals;
    primitive.uv0 = shape.uvs;
    primitive.indices = shape.indices;
    primitive.bounds_min = glm::vec3(-0.5f, 0.0f, -0.5f);
    primitive.bounds_max = glm::vec3(0.5f, 1.0f, 0.5f);
    anim::Mesh mesh;
    mesh.name = "stool";
    mesh.primitives.push_back(primitive);
    model.meshes.push_back(mesh);
    model.add_mesh_instance(0, 0, -1);
    model.scenes.push_back(anim::Scene{"stool", {0}});
    model.default_scene = 0;
    return model;
}

}  // namespace

TEST_CASE("latticeskin-table1 bends the built-in models and a user's mesh: JSON, text, Plate 1") {
    test::TemporaryFolder folder;
    const std::filesystem::path stool_path = folder.path / "stool.glb";
    const std::filesystem::path moved_path = folder.path / "moved_stool.gltf";
    REQUIRE(gltf::write_model_file(stool(glm::vec3(0.0f)), stool_path).ok());
    REQUIRE(gltf::write_model_file(stool(glm::vec3(4.0f, -2.0f, 8.0f)), moved_path).ok());

    const Run json_run =
        run_table1("'" + stool_path.string() + "' '" + moved_path.string() + "' --json", folder);
    INFO(json_run.err);
    REQUIRE(json_run.status == 0);
    const nlohmann::json table = nlohmann::json::parse(json_run.out);
    REQUIRE(table.is_object());
    CHECK(table.size() == 4);
    for (const char* name : {"cube", "bookcase", "stool", "moved_stool"}) {
        INFO(name);
        REQUIRE(table.contains(name));
        const nlohmann::json& row = table[name];
        CHECK(row.size() == 3);
        REQUIRE(row["undeformed"].is_number_unsigned());
        REQUIRE(row["deformed"].is_number_unsigned());
        REQUIRE(row["added_histogram"].is_array());
        REQUIRE(row["added_histogram"].size() == 10);
        const long undeformed = row["undeformed"], deformed = row["deformed"];
        long sum = 0;
        for (const nlohmann::json& bin : row["added_histogram"]) {
            REQUIRE(bin.is_number_integer());
            sum += bin.get<long>();
        }
        CHECK(sum == deformed - undeformed);  // every added triangle is somewhere along y
        CHECK(deformed > undeformed);         // flat faces, bent: refined
    }
    CHECK(table["cube"]["undeformed"] == 12);
    CHECK(table["bookcase"]["undeformed"] == 108);
    CHECK(table["stool"]["undeformed"] == 60);
    // The lattice is fitted to the mesh wherever the node puts it: the same bend, the same
    // counts (the histogram may differ by rounding where centroids lie on a bin's border).
    CHECK(table["moved_stool"]["undeformed"] == table["stool"]["undeformed"]);
    CHECK(table["moved_stool"]["deformed"] == table["stool"]["deformed"]);

    const Run text = run_table1("'" + stool_path.string() + "'", folder);
    REQUIRE(text.status == 0);
    CHECK(text.out.find("12 -> 176") != std::string::npos);  // the paper's cube, beside ours
    CHECK(text.out.find("108 -> 1368") != std::string::npos);
    CHECK(text.out.find("chair 1232 -> 1407") != std::string::npos);
    CHECK(text.out.find("venus 1396 -> 1718") != std::string::npos);
    CHECK(text.out.find("stool") != std::string::npos);
    CHECK(text.out.find("added triangles along y") != std::string::npos);

#ifdef LATTICESKIN_TABLE1_IMAGES
    const std::filesystem::path plate = folder.path / "plate";
    const Run images =
        run_table1("'" + stool_path.string() + "' --images '" + plate.string() + "'", folder);
    INFO(images.err);
    REQUIRE(images.status == 0);
    CHECK(images.out.find("Plate 1: " + (plate / "plate1.png").string()) != std::string::npos);
    for (const char* file :
         {"plate1.png", "plate1-cube.png", "plate1-bookcase.png", "plate1-stool.png"}) {
        INFO(file);
        CHECK(std::filesystem::file_size(plate / file) > 1000);
    }
#endif
}

TEST_CASE("latticeskin-table1 refuses bad arguments and files clearly") {
    test::TemporaryFolder folder;
    Run run = run_table1("--bogus", folder);
    CHECK(run.status == 2);
    CHECK(run.err.find("unknown argument '--bogus'") != std::string::npos);
    run = run_table1("'" + (folder.path / "missing.gltf").string() + "'", folder);
    CHECK(run.status == 1);
    CHECK(run.err.find("missing.gltf: cannot read") != std::string::npos);
    const std::filesystem::path cube = folder.path / "cube.glb";
    REQUIRE(gltf::write_model_file(stool(glm::vec3(0.0f)), cube).ok());
    run = run_table1("'" + cube.string() + "'", folder);
    CHECK(run.status == 1);
    CHECK(run.err.find("the name 'cube' is taken") != std::string::npos);
}
