// Smoke tests of the samples. latticeskin-turntable: the default asset, the RBF bend, the
// jiggle and the FEM each write frames and a contact sheet, not blank, with the silhouette
// changing across frames; clear errors for bad arguments and models. latticeskin-engine-draw:
// its own shaders draw the walker, and deforming once gives the silhouette deforming per pass
// gives. latticeskin-viewer: a few frames in a GLFW window under xvfb-run, its screenshot and
// the refinement's share of the frame it prints.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb_image.h>

#include <latticeskin/offline/bake_writer.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/body.h>

#include "test_support.h"

namespace {

namespace fs = std::filesystem;

// Runs `program` with `arguments`; returns its exit code, its stdout and stderr in `output`.
int run(const std::string& program, const std::string& arguments, std::string& output) {
    const fs::path log =
        fs::temp_directory_path() / ("latticeskin-samples-" + std::to_string(getpid()) + ".log");
    const std::string command = program + " " + arguments + " > " + log.string() + " 2>&1";
    const int status = std::system(command.c_str());
    output.clear();
    if (FILE* file = std::fopen(log.c_str(), "r")) {
        char buffer[4096];
        for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, file)) > 0;)
            output.append(buffer, n);
        std::fclose(file);
    }
    fs::remove(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run_turntable(const std::string& arguments, std::string& output) {
    return run(LATTICESKIN_TURNTABLE, arguments, output);
}

struct Frame {
    int width = 0, height = 0;
    std::vector<bool> covered;  // pixels that differ from the background (the corner pixel)
};

Frame load(const fs::path& path) {
    Frame frame;
    int channels = 0;
    unsigned char* pixels = stbi_load(path.c_str(), &frame.width, &frame.height, &channels, 4);
    REQUIRE_MESSAGE(pixels != nullptr, path.string());
    for (int i = 0; i < frame.width * frame.height; ++i) {
        bool differs = false;
        for (int c = 0; c < 3; ++c)
            differs |= std::abs(pixels[4 * i + c] - pixels[c]) > 8;
        frame.covered.push_back(differs);
    }
    stbi_image_free(pixels);
    return frame;
}

// Runs the turntable into a fresh folder; checks the frames and the contact sheet and returns
// the program's output.
std::string check_turntable(const std::string& arguments, int frame_count, int columns) {
    const fs::path out = fs::temp_directory_path() /
                         ("latticeskin-turntable-" + std::to_string(getpid()) + "-frames");
    fs::remove_all(out);
    std::string output;
    const int code = run_turntable(arguments + " --frames " + std::to_string(frame_count) +
                                       " --size 64x48 --backend osmesa --out " + out.string(),
                                   output);
    INFO(output);
    REQUIRE(code == 0);
    CHECK(output.find("contact sheet: " + (out / "contact-sheet.png").string()) !=
          std::string::npos);
    CHECK(output.find("average frame time") != std::string::npos);
    CHECK(output.find("% of the frame") != std::string::npos);  // the refinement's share
    std::vector<Frame> frames;
    for (int f = 0; f < frame_count; ++f) {
        frames.push_back(load(out / ("frame-000" + std::to_string(f) + ".png")));
        CHECK(frames.back().width == 64);
        CHECK(frames.back().height == 48);
        int covered = 0;
        for (const bool c : frames.back().covered)
            covered += c;
        CHECK(covered > 64 * 48 / 20);  // not blank
    }
    // The model's silhouette changes from frame to frame (the camera orbits and it moves).
    for (int f = 1; f < frame_count; ++f) {
        int changed = 0;
        for (std::size_t i = 0; i < frames[0].covered.size(); ++i)
            changed += frames[f - 1].covered[i] != frames[f].covered[i];
        CHECK(changed > 20);
    }
    const Frame sheet = load(out / "contact-sheet.png");
    const int rows = (frame_count + columns - 1) / columns;
    CHECK(sheet.width == columns * 64);  // full-size tiles
    CHECK(sheet.height == rows * 48);
    CHECK_FALSE(fs::exists(out / ("frame-000" + std::to_string(frame_count) + ".png")));
    fs::remove_all(out);
    return output;
}

// The number after `label` in the output.
long number_after(const std::string& output, const std::string& label) {
    const std::size_t at = output.find(label);
    REQUIRE_MESSAGE(at != std::string::npos, label);
    return std::strtol(output.c_str() + at + label.size(), nullptr, 10);
}

}  // namespace

TEST_CASE("the turntable renders the default asset: frames whose silhouette changes, a sheet") {
    const std::string output = check_turntable("--cage", 3, 2);
    CHECK(output.find("scene: body (the built-in default asset)") != std::string::npos);
    CHECK(output.find("animation: walk") != std::string::npos);
    // Vertices: the body's own (64x48 pixels are below the pixels mode's size to refine at).
    CHECK(number_after(output, "last frame: ") > 500);
}

TEST_CASE("the turntable renders Table 1's cube and bookcase bent by the RBF controller") {
    const std::string output = check_turntable("--controller rbf-bend --wireframe", 3, 2);
    CHECK(output.find("RBF bend (Table 1): cube (12 triangles), bookcase (108 triangles)") !=
          std::string::npos);
    CHECK(number_after(output, "at most ") > 12 + 108);  // the bend refined them
}

TEST_CASE("the turntable plays the default asset with a mass-spring jiggle on its skeleton") {
    const std::string output = check_turntable("--controller jiggle", 3, 2);
    CHECK(output.find("skeleton + mass-spring jiggle") != std::string::npos);
}

TEST_CASE("the turntable plays the default asset with an FEM body retargeted to its lattice") {
    const std::string output = check_turntable("--controller fem", 3, 2);
    CHECK(output.find("skeleton + FEM (") != std::string::npos);
}

TEST_CASE("the turntable plays a bake without its model, frame for frame as the model itself") {
    const fs::path folder =
        fs::temp_directory_path() / ("latticeskin-turntable-" + std::to_string(getpid()) + "-bake");
    fs::remove_all(folder);
    fs::create_directories(folder);
    // The default asset's bake: the body with default options, as the turntable builds it.
    latticeskin::Result<latticeskin::anim::Model> body =
        latticeskin::procedural::build_implicit_body(latticeskin::procedural::default_body());
    REQUIRE(body.ok());
    latticeskin::Result<latticeskin::character::CharacterAsset> asset =
        latticeskin::offline::build_character(
            std::make_shared<const latticeskin::anim::Model>(std::move(body).value()));
    REQUIRE(asset.ok());
    const fs::path bake = folder / "body.bake";
    REQUIRE(latticeskin::offline::save_bake_file(*asset, bake).ok());

    std::string from_model, from_bake;
    const std::string common = " --frames 3 --size 64x48 --backend osmesa --out ";
    REQUIRE(run_turntable(common + (folder / "model").string(), from_model) == 0);
    INFO(from_bake);
    REQUIRE(run_turntable(bake.string() + common + (folder / "bake").string(), from_bake) == 0);
    CHECK(from_bake.find("scene: body.bake") != std::string::npos);
    CHECK(from_bake.find("animation: walk") != std::string::npos);
    const auto bytes = [](const fs::path& path) {
        std::string content;
        if (FILE* file = std::fopen(path.c_str(), "rb")) {
            char buffer[4096];
            for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, file)) > 0;)
                content.append(buffer, n);
            std::fclose(file);
        }
        return content;
    };
    for (const char* frame : {"frame-0000.png", "frame-0001.png", "frame-0002.png"}) {
        const std::string a = bytes(folder / "model" / frame), b = bytes(folder / "bake" / frame);
        CHECK(!a.empty());
        CHECK(a == b);
    }
    fs::remove_all(folder);
}

TEST_CASE("the turntable refuses bad arguments and models clearly") {
    std::string output;
    CHECK(run_turntable("--frames 0", output) == 2);
    CHECK(output.find("--frames: '0' is not 1..10000") != std::string::npos);
    CHECK(run_turntable("--ffd-path magic", output) == 2);
    CHECK(output.find("is not uniform, texture or buffer") != std::string::npos);
    CHECK(run_turntable("--controller magic", output) == 2);
    CHECK(output.find("is not rbf-bend, jiggle or fem") != std::string::npos);
    CHECK(run_turntable("--bogus", output) == 2);
    const fs::path out = fs::temp_directory_path() /
                         ("latticeskin-turntable-" + std::to_string(getpid()) + "-errors");
    const std::string frames = (out / "frames").string();  // out itself holds broken.gltf
    CHECK(run_turntable("/nonexistent-folder/model.gltf --out " + frames, output) == 1);
    CHECK(output.find("model.gltf: cannot read") != std::string::npos);  // the importer's message
    const fs::path broken = out / "broken.gltf";
    fs::create_directories(out);
    if (FILE* file = std::fopen(broken.c_str(), "w")) {
        std::fputs(R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":)"
                   R"({"POSITION":7}}]}]})",
                   file);
        std::fclose(file);
    }
    CHECK(run_turntable(broken.string() + " --out " + frames, output) == 1);
    CHECK(output.find("broken.gltf: meshes[0].primitives[0]") != std::string::npos);
    CHECK(run_turntable("--anim run --out " + frames, output) == 1);
    CHECK(output.find("--anim 'run': no such animation (the model's animations: 0 'walk')") !=
          std::string::npos);
    CHECK(run_turntable("--controller rbf-bend --anim 0 --out " + frames, output) == 1);
    CHECK(run_turntable("--frames 1 --size 32x32 --out /proc/latticeskin-cannot-exist", output) ==
          1);
    CHECK(output.find("cannot create the output folder") != std::string::npos);
    fs::remove_all(out);
}

TEST_CASE(
    "the engine sample draws with its own shaders, the same image deformed once or per pass") {
    const fs::path folder =
        fs::temp_directory_path() / ("latticeskin-engine-" + std::to_string(getpid()));
    fs::create_directories(folder);
    std::string output;
    REQUIRE(run(LATTICESKIN_ENGINE_DRAW, "--size 96x96 --out " + (folder / "pass.png").string(),
                output) == 0);
    INFO(output);
    CHECK(output.find("deformed in each pass by the contract") != std::string::npos);
    CHECK(output.find("in 2 passes (shadow, colour)") != std::string::npos);
    REQUIRE(run(LATTICESKIN_ENGINE_DRAW,
                "--size 96x96 --deform-once --out " + (folder / "once.png").string(), output) == 0);
    CHECK(output.find("vertices deformed once") != std::string::npos);
    const Frame pass = load(folder / "pass.png");
    const Frame once = load(folder / "once.png");
    int covered = 0, changed = 0;
    for (std::size_t i = 0; i < pass.covered.size(); ++i) {
        covered += pass.covered[i];
        changed += pass.covered[i] != once.covered[i];
    }
    CHECK(covered > 96 * 96 / 20);
    CHECK(changed <= 96 * 96 / 500);  // the same silhouette, shadow included
    CHECK(run(LATTICESKIN_ENGINE_DRAW, "--size 3x3", output) == 2);
    fs::remove_all(folder);
}

TEST_CASE("the viewer renders a few frames in a window under xvfb-run and saves a screenshot") {
    if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
        latticeskin::test::report_skipped("xvfb-run is not installed (apt-get install xvfb xauth)");
        return;
    }
    const fs::path screenshot =
        fs::temp_directory_path() / ("latticeskin-viewer-" + std::to_string(getpid()) + ".png");
    fs::remove(screenshot);
    std::string output;
#ifdef LATTICESKIN_VIEWER_PRELOAD
    const std::string preload = "env LD_PRELOAD=" LATTICESKIN_VIEWER_PRELOAD " ";
#else
    const std::string preload;
#endif
    const int code = run("xvfb-run -a " + preload + LATTICESKIN_VIEWER,
                         "--frames 3 --size 96x72 --screenshot " + screenshot.string(), output);
    INFO(output);
    REQUIRE(code == 0);
    CHECK(output.find("screenshot: " + screenshot.string() + " (96x72, after 3 frames)") !=
          std::string::npos);
    // "refinement pixels: M ms per frame, S% of the frame time": the screen-space mode's share.
    const std::size_t share = output.find("refinement pixels: ");
    REQUIRE(share != std::string::npos);
    const std::size_t percent = output.find("% of the frame time", share);
    REQUIRE(percent != std::string::npos);
    const double ms = std::strtod(output.c_str() + share + 19, nullptr);
    const double fraction = std::strtod(output.c_str() + output.rfind(' ', percent) + 1, nullptr);
    CHECK(ms >= 0.0);
    CHECK(fraction >= 0.0);
    CHECK(fraction <= 100.0);
    const Frame frame = load(screenshot);
    CHECK(frame.width == 96);
    CHECK(frame.height == 72);
    int covered = 0;
    for (const bool c : frame.covered)
        covered += c;
    CHECK(covered > 96 * 72 / 20);
    fs::remove(screenshot);

    CHECK(run(LATTICESKIN_VIEWER, "--frames 2", output) == 2);
    CHECK(output.find("--frames and --screenshot go together") != std::string::npos);
    CHECK(run(LATTICESKIN_VIEWER, "--refine sometimes", output) == 2);
    CHECK(output.find("--refine: 'sometimes' is not off, pixels or fraction") != std::string::npos);
    CHECK(run(LATTICESKIN_VIEWER, "--refine-pixels -1", output) == 2);
}

TEST_CASE("the viewer's scripted right-drag moves the grabbed point onto its target (DMFFD)") {
    if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
        latticeskin::test::report_skipped("xvfb-run is not installed (apt-get install xvfb xauth)");
        return;
    }
    const fs::path screenshot = fs::temp_directory_path() /
                                ("latticeskin-viewer-drag-" + std::to_string(getpid()) + ".png");
    std::string output;
#ifdef LATTICESKIN_VIEWER_PRELOAD
    const std::string preload = "env LD_PRELOAD=" LATTICESKIN_VIEWER_PRELOAD " ";
#else
    const std::string preload;
#endif
    const int code = run(
        "xvfb-run -a " + preload + LATTICESKIN_VIEWER,
        "--frames 6 --size 160x120 --drag 0.5,0.45,0.58,0.38 --screenshot " + screenshot.string(),
        output);
    INFO(output);
    REQUIRE(code == 0);
    // "drag: mesh instance M, primitive P, triangle T; the point at (x, y, z), D cells from its
    // target": the mouse ray found the surface and the point reached the target.
    const std::size_t at = output.find("cells from its target");
    REQUIRE(at != std::string::npos);
    const std::size_t begin = output.rfind(' ', output.rfind(' ', at) - 1);
    REQUIRE(begin != std::string::npos);
    char* end = nullptr;
    const double cells = std::strtod(output.c_str() + begin, &end);
    REQUIRE(end == output.c_str() + output.rfind(' ', at));  // the whole number was read
    CHECK(cells < 1e-6);
    fs::remove(screenshot);

    CHECK(run(LATTICESKIN_VIEWER, "--drag 0.5,0.5,0.6,0.5", output) == 2);
    CHECK(output.find("--drag needs --frames") != std::string::npos);
    CHECK(run(LATTICESKIN_VIEWER, "--frames 2 --screenshot x.png --drag 0.5,0.5,1.5", output) == 2);
    CHECK(output.find("--drag: '0.5,0.5,1.5' is not X0,Y0,X1,Y1 with 0..1 each") !=
          std::string::npos);
}
