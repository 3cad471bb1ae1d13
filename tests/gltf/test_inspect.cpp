// latticeskin-inspect end to end on a model written by the tests.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include <latticeskin/character/bake.h>
#include <latticeskin/gltf/writer.h>

#include "models.h"
#include "raw_gltf.h"

using namespace latticeskin;

namespace {

struct Run {
    int status = -1;
    std::string out;
    std::string err;
};

Run run_tool(const char* program, const std::string& arguments,
             const test::TemporaryFolder& folder) {
    const std::filesystem::path err_file = folder.path / "stderr.txt";
    const std::string command =
        std::string("'") + program + "' " + arguments + " 2>'" + err_file.string() + "'";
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

Run run_inspect(const std::string& arguments, const test::TemporaryFolder& folder) {
    return run_tool(LATTICESKIN_INSPECT, arguments, folder);
}

}  // namespace

TEST_CASE("latticeskin-inspect dumps the closed-form arm in the reference format") {
    test::TemporaryFolder folder;
    const std::string path = (folder.path / "arm.glb").string();
    REQUIRE(gltf::write_model_file(test::bending_arm(), path).ok());

    const Run summary = run_inspect("'" + path + "'", folder);
    CHECK(summary.status == 0);
    CHECK(summary.out.find("animation 0 \"bend\": 1 s, 1 channels, LINEAR") != std::string::npos);

    const Run json_summary = run_inspect("'" + path + "' --json", folder);
    REQUIRE(json_summary.status == 0);
    const nlohmann::json parsed_summary = nlohmann::json::parse(json_summary.out);
    CHECK(parsed_summary["nodes"] == 3);
    CHECK(parsed_summary["skins"][0]["joints"] == 2);

    const Run dump = run_inspect("'" + path + "' --anim bend --times 0.5,1,2 --mode lbs", folder);
    REQUIRE_MESSAGE(dump.status == 0, dump.err);
    const nlohmann::json out = nlohmann::json::parse(dump.out);
    CHECK(out["model"] == path);
    CHECK(out["anim"] == 0);
    CHECK(out["animName"] == "bend");
    CHECK(out["duration"] == 1.0);
    CHECK(out["loop"] == "clamp");
    REQUIRE(out["times"].size() == 3);
    for (std::size_t i = 0; i < 3; ++i) {
        const nlohmann::json& frame = out["times"][i];
        const float degrees =
            90.0f * std::min(frame["t"].get<float>(), 1.0f) * (i == 0 ? 1.0f : 1.0f);
        const test::ArmPose expected = test::bending_arm_at(degrees);
        const nlohmann::json& mesh = frame["meshes"][0];
        CHECK(mesh["node"] == 2);
        CHECK(mesh["skinned"] == true);
        CHECK(mesh["count"] == 3);
        for (int v = 0; v < 3; ++v) {
            const glm::vec3 position(mesh["positions"][3 * v].get<float>(),
                                     mesh["positions"][3 * v + 1].get<float>(),
                                     mesh["positions"][3 * v + 2].get<float>());
            CHECK(glm::length(position - expected.positions[std::size_t(v)]) < 1e-5f);
        }
        CHECK(frame["joints"].size() == 2);
        CHECK(frame["nodes"].size() == 3);
        CHECK(frame["nodes"][2]["matrix"][12] == 5.0);  // the arm node's own translation
    }
    const Run rest = run_inspect("'" + path + "' --times 0", folder);
    REQUIRE(rest.status == 0);
    CHECK(nlohmann::json::parse(rest.out)["anim"] == -1);

    // The skeletal lattice's path, in the same format: the arm's three vertices are few
    // enough for the lattice to follow the closed form closely.
    const Run lattice = run_inspect(
        "'" + path + "' --anim bend --times 0.5,1 --mode lattice --cell-size 0.3", folder);
    REQUIRE_MESSAGE(lattice.status == 0, lattice.err);
    const nlohmann::json by_lattice = nlohmann::json::parse(lattice.out);
    CHECK(by_lattice["mode"] == "lattice");
    for (const nlohmann::json& frame : by_lattice["times"]) {
        const test::ArmPose expected =
            test::bending_arm_at(90.0f * std::min(frame["t"].get<float>(), 1.0f));
        const nlohmann::json& positions = frame["meshes"][0]["positions"];
        for (int v = 0; v < 3; ++v) {
            const glm::vec3 position(positions[3 * v].get<float>(),
                                     positions[3 * v + 1].get<float>(),
                                     positions[3 * v + 2].get<float>());
            CHECK(glm::length(position - expected.positions[std::size_t(v)]) < 1e-3f);
        }
    }
}

TEST_CASE("latticeskin-inspect refuses bad input with one line and status 1") {
    test::TemporaryFolder folder;
    const std::string bad = (folder.path / "bad.gltf").string();
    std::ofstream(bad) << "{\"asset\": {\"version\": \"1.0\"}}";
    const Run refused = run_inspect("'" + bad + "'", folder);
    CHECK(refused.status == 1);
    CHECK(refused.err == "latticeskin-inspect: bad.gltf: asset.version \"1.0\" is not 2.x\n");

    const std::string arm = (folder.path / "arm.glb").string();
    REQUIRE(gltf::write_model_file(test::bending_arm(), arm).ok());
    const Run unknown = run_inspect("'" + arm + "' --anim walk --times 0", folder);
    CHECK(unknown.status == 1);
    CHECK(
        unknown.err ==
        "latticeskin-inspect: --anim walk: no animation with that index or name (1 animations)\n");
    const Run mode = run_inspect("'" + arm + "' --mode morph --times 0", folder);
    CHECK(mode.status == 2);  // a bad command line
    CHECK(mode.err.starts_with(
        "latticeskin-inspect: --mode morph is not supported (supported: lbs|lattice)\n"));
    const Run missing_lattice =
        run_inspect("'" + arm + "' --mode lattice --lattice-file nowhere.lat --times 0", folder);
    CHECK(missing_lattice.status == 1);
    CHECK(missing_lattice.err.starts_with("latticeskin-inspect: nowhere.lat: cannot read: "));
    CHECK(run_inspect("'" + arm + "' --times 1,x", folder).status == 2);
}

TEST_CASE("latticeskin-bake takes every asset option, and inspect reads its bake like the model") {
    test::TemporaryFolder folder;
    const std::string arm = (folder.path / "arm.glb").string();
    const std::string bake = (folder.path / "arm.bake").string();
    REQUIRE(gltf::write_model_file(test::bending_arm(), arm).ok());
    // Every CharacterOptions field away from its default.
    const std::string options =
        " --cell-size 0.3 --max-control-points 2000 --margin 0.05 --bones 2 --smoothness 0.02 "
        "--rigid-prior 0.03 --direct-threshold 0.05 --samples-per-clip 10 --no-refinement "
        "--refine-threshold 0.004 --refine-hysteresis 0.25 --refine-depth 3 --refine-budget 100 "
        "--refine-budget-factor 2 --refine-boundary resubdivide --refine-exact";
    const Run baked =
        run_tool(LATTICESKIN_BAKE, "'" + arm + "'" + options + " -o '" + bake + "'", folder);
    REQUIRE_MESSAGE(baked.status == 0, baked.err);
    Result<character::CharacterAsset> asset = character::load_bake_file(bake);
    REQUIRE_MESSAGE(asset.ok(), asset.status().message());
    const character::CharacterOptions& o = asset->options();
    CHECK_FALSE(o.lattice.resolution.has_value());
    CHECK(o.lattice.cell_size == 0.3);
    CHECK(o.lattice.max_control_points == 2000);
    CHECK(o.lattice.margin == 0.05);
    CHECK(o.skeletal.bones_per_point == 2);
    CHECK(o.skeletal.smoothness == 0.02);
    CHECK(o.skeletal.rigid_prior == 0.03);
    CHECK(o.direct_threshold == 0.05);
    CHECK(o.samples_per_clip == 10);
    CHECK_FALSE(o.refinement);
    CHECK(o.refine.threshold == 0.004);
    CHECK(o.refine.hysteresis == 0.25);
    CHECK(o.refine.max_depth == 3);
    CHECK(o.refine.triangle_budget == 100);
    CHECK(o.refine_budget_factor == 2.0);
    CHECK(o.refine.boundary == refine::BoundaryPolicy::resubdivide);
    CHECK_FALSE(o.refine.use_bounds);
    CHECK(asset->model().clips[0].name == "bend");  // the model travels with it

    // The bake's lattice path is the one inspect builds from the model with the same options.
    const std::string request = " --anim bend --times 0.5,1 --mode lattice";
    const Run from_model = run_inspect("'" + arm + "'" + request + options, folder);
    const Run from_bake = run_inspect("'" + bake + "'" + request, folder);
    REQUIRE_MESSAGE(from_model.status == 0, from_model.err);
    REQUIRE_MESSAGE(from_bake.status == 0, from_bake.err);
    CHECK(nlohmann::json::parse(from_bake.out)["times"] ==
          nlohmann::json::parse(from_model.out)["times"]);
    const Run summary = run_inspect("'" + bake + "'", folder);
    CHECK(summary.status == 0);
    CHECK(summary.out.find("animation 0 \"bend\"") != std::string::npos);
    // A bake brings its own character: asset options with it are a usage error.
    CHECK(run_inspect("'" + bake + "' --bones 3", folder).status == 2);
    CHECK(run_tool(LATTICESKIN_BAKE, "'" + arm + "' --refine-boundary sideways -o x", folder)
              .status == 2);
}
