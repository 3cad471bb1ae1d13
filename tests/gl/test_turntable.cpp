// latticeskin-turntable for asset pipelines: batches (files, folders, a list; one folder per
// model, past a broken one, exit status 1 naming it), --anim all (every clip's frames and sheet,
// one labelled sheet), report.json (its keys, a deviation that is 0 where every vertex follows
// its bones and the lattice fraction is 0), the backdrop options, and --compare (0 changed
// pixels against its own output, the exact count of pixels edited in a reference frame), and
// --animated webp (read by webpmux, an independent reader: the frame count and canvas size);
// on a shared model, the report's deviation is what latticeskin-inspect's dumps of the lattice
// path and of linear blend skinning at the rendered times give; --panels (each panel the frame
// a run with that one option draws); --camera fixed (a still model's frames identical, the
// backdrop of a clip's frames still). --refine: off does no refinement work, the pixels mode
// refines less the smaller the picture (nothing below its minimum size on screen) and the
// coarser its threshold, and several modes render side by side.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <latticeskin/demo/image.h>
#include <latticeskin/offline/bake_writer.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>

#include "builtin_bake.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using latticeskin::demo::Image;
using Json = nlohmann::json;

int run_turntable(const std::string& arguments, std::string& output) {
    const fs::path log = fs::temp_directory_path() /
                         ("latticeskin-turntable-test-" + std::to_string(getpid()) + ".log");
    const std::string command =
        std::string(LATTICESKIN_TURNTABLE) + " " + arguments + " > " + log.string() + " 2>&1";
    const int status = std::system(command.c_str());
    output.clear();
    std::ifstream file(log);
    output.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    fs::remove(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A fresh folder for one test.
fs::path scratch(const std::string& name) {
    const fs::path folder = fs::temp_directory_path() /
                            ("latticeskin-turntable-" + std::to_string(getpid()) + "-" + name);
    fs::remove_all(folder);
    fs::create_directories(folder);
    return folder;
}

Json read_json(const fs::path& path) {
    std::ifstream file(path);
    REQUIRE_MESSAGE(file.good(), path.string());
    return Json::parse(file);
}

Image read(const fs::path& path) {
    latticeskin::Result<Image> image = latticeskin::demo::read_png(path);
    REQUIRE_MESSAGE(image.ok(), path.string());
    return std::move(image).value();
}

// The walker (quick to build) as a bake with `clips` clips: its walk and copies named
// "<name> 2", "<name> 3", ...; 0: none (a still model). Built with `options`.
void write_walker_bake(const fs::path& path, int clips = 1,
                       const latticeskin::character::CharacterOptions& options = {},
                       const std::string& clip_name = "walk") {
    latticeskin::Result<latticeskin::anim::Model> walker =
        latticeskin::procedural::build_creature(latticeskin::procedural::walker());
    REQUIRE(walker.ok());
    walker->clips[0].name = clip_name;
    for (int k = 1; k < clips; ++k) {
        latticeskin::anim::AnimationClip copy = walker->clips[0];
        copy.name.append(" ").append(std::to_string(k + 1));
        walker->clips.push_back(std::move(copy));
    }
    if (clips == 0) walker->clips.clear();
    latticeskin::Result<latticeskin::character::CharacterAsset> asset =
        latticeskin::offline::build_character(
            std::make_shared<const latticeskin::anim::Model>(std::move(walker).value()), options);
    REQUIRE(asset.ok());
    REQUIRE(latticeskin::offline::save_bake_file(*asset, path).ok());
}

void write_broken_gltf(const fs::path& path) {
    std::ofstream file(path);
    file << R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":)"
            R"({"POSITION":7}}]}]})";
}

constexpr const char* kSmall = " --frames 2 --size 64x48 --backend osmesa";

// The keys every report has, and those of a rendered model's.
void check_rendered_report(const Json& report, int frames, std::size_t clips) {
    INFO(report.dump(2));
    CHECK(report["failed"] == false);
    CHECK(report["frames"] == frames * int(clips));
    REQUIRE(report["clips"].size() == clips);
    CHECK(report["triangles"]["min"].get<int>() > 0);
    CHECK(report["triangles"]["max"].get<int>() >= report["triangles"]["min"].get<int>());
    CHECK(report["warnings"].is_array());
    for (const Json& clip : report["clips"]) {
        CHECK(clip["frames"] == frames);
        CHECK(clip["triangles"]["min"].get<int>() > 0);
        CHECK(clip["frame_ms"].get<double>() > 0.0);
        CHECK(clip.contains("refinement"));
        // The refinement stage is part of the update, which is part of the frame.
        CHECK(clip["refinement_ms"].get<double>() >= 0.0);
        CHECK(clip["refinement_ms"].get<double>() <= clip["update_ms"].get<double>());
        CHECK(clip["refinement_share"].get<double>() >= 0.0);
        CHECK(clip["refinement_share"].get<double>() <= 1.0);
        CHECK(clip["refine"] == "pixels");  // the default, with the turntable's camera
    }
}

// One clip's report of the bending tube at its most bent pose (t = 1 s), `frames` frames from
// there.
Json tube_clip(const fs::path& out, const std::string& arguments, int frames = 1) {
    std::string output;
    const int code = run_turntable(latticeskin::test::builtin_bake("tube") + " --time 1 --frames " +
                                       std::to_string(frames) + " --backend osmesa --out " +
                                       out.string() + " " + arguments,
                                   output);
    INFO(output);
    REQUIRE(code == 0);
    CHECK(output.find("% of the frame") != std::string::npos);
    const Json report = read_json(out / "report.json");
    REQUIRE(report["clips"].size() == 1);
    return report["clips"][0];
}

std::uint64_t evaluated(const Json& clip) {
    return clip["refinement"].is_null()
               ? 0
               : clip["refinement"]["evaluated_nodes"].get<std::uint64_t>();
}

}  // namespace

TEST_CASE("a turntable batch renders every model into its own folder, past a broken one") {
    const fs::path folder = scratch("batch");
    const fs::path models = folder / "models", more = folder / "more", out = folder / "out";
    fs::create_directories(models);
    fs::create_directories(more);
    write_walker_bake(models / "alpha.bake");
    write_broken_gltf(models / "broken.gltf");
    fs::copy_file(models / "alpha.bake",
                  more / "alpha.bake");  // the same stem as the folder's first
    {
        std::ofstream ignored(models / "notes.txt");  // not a model: the folder skips it
        ignored << "not a model\n";
    }
    std::string output;
    const int code = run_turntable(
        models.string() + " " + (more / "alpha.bake").string() + kSmall + " --out " + out.string(),
        output);
    INFO(output);
    CHECK(code == 1);
    CHECK(output.find("batch: 3 models, 2 rendered, 1 failed") != std::string::npos);
    CHECK(output.find("failed: " + (models / "broken.gltf").string() + " (") != std::string::npos);
    for (const char* stem : {"alpha", "alpha-2"}) {
        for (const char* file : {"frame-0000.png", "frame-0001.png", "contact-sheet.png"}) {
            const Image image = read(out / stem / file);
            CHECK(image.width == (std::string(file) == "contact-sheet.png" ? 128 : 64));
        }
        const Json report = read_json(out / stem / "report.json");
        check_rendered_report(report, 2, 1);
        CHECK(report["clips"][0]["name"] == "walk");
        CHECK(report["lattice_vertex_fraction"].get<double>() > 0.5);
        // The lattice only approximates the skin: a small deviation, not none.
        CHECK(report["deviation_rms"].get<double>() > 1e-6);
        CHECK(report["deviation_max"].get<double>() >= report["deviation_rms"].get<double>());
        CHECK(report["deviation_max"].get<double>() < 0.1);  // of the diagonal
    }
    const Json broken = read_json(out / "broken" / "report.json");
    CHECK(broken["failed"] == true);
    CHECK(broken["error"].get<std::string>().find("broken.gltf: meshes[0].primitives[0]") !=
          std::string::npos);
    CHECK(broken["frames"] == 0);
    CHECK_FALSE(fs::exists(out / "notes"));

    // --list: the same models, one path a line; a second run replaces the first's output.
    {
        std::ofstream list(folder / "list.txt");
        list << "# models\n" << (models / "alpha.bake").string() << "\n\n";
    }
    CHECK(run_turntable(
              "--list " + (folder / "list.txt").string() + kSmall + " --out " + out.string(),
              output) == 0);
    CHECK(output.find("batch: 1 models, 1 rendered, 0 failed") != std::string::npos);
    CHECK(read_json(out / "alpha" / "report.json")["failed"] == false);
    fs::remove_all(folder);
}

TEST_CASE("--refine: off does no refinement work, and in pixels a smaller picture refines less") {
    const fs::path folder = scratch("refine");
    const Json off = tube_clip(folder / "off", "--refine off --size 400x400", 2);
    INFO(off.dump(2));
    CHECK(off["refine"] == "off");
    CHECK(off["refinement"].is_null());  // not one refining frame
    CHECK(off["refinement_ms"].get<double>() == 0.0);
    CHECK(off["refinement_share"].get<double>() == 0.0);
    const int input = off["triangles"]["max"].get<int>();
    CHECK(off["triangles"]["min"] == input);

    // A 1-pixel threshold: the larger the picture, the more pixels per unit, the finer the
    // threshold; below its minimum size on screen the tube does not refine at all.
    std::vector<Json> clips;
    for (const int size : {32, 160, 400}) {
        const std::string s = std::to_string(size);
        clips.push_back(
            tube_clip(folder / s, "--refine pixels --refine-pixels 1 --size " + s + "x" + s));
        INFO(clips.back().dump(2));
        CHECK(clips.back()["refine"] == "pixels");
        CHECK(clips.back()["refinement_share"].get<double>() >= 0.0);
        CHECK(clips.back()["refinement_share"].get<double>() <= 1.0);
    }
    CHECK(clips[0]["refinement"].is_null());
    CHECK(clips[0]["refinement_ms"].get<double>() == 0.0);
    CHECK(clips[0]["triangles"]["max"] == input);
    for (std::size_t k = 1; k < clips.size(); ++k) {
        CHECK(clips[k]["triangles"]["max"].get<int>() >=
              clips[k - 1]["triangles"]["max"].get<int>());
        CHECK(evaluated(clips[k]) >= evaluated(clips[k - 1]));
    }
    CHECK(clips.back()["triangles"]["max"].get<int>() > input);
    CHECK(clips.back()["refinement_ms"].get<double>() > 0.0);
    // A coarser threshold refines less at the same size.
    const Json coarse = tube_clip(folder / "coarse", "--refine-pixels 50 --size 400x400");
    CHECK(coarse["triangles"]["max"].get<int>() < clips.back()["triangles"]["max"].get<int>());
    fs::remove_all(folder);
}

TEST_CASE("--refine off,pixels renders each mode and puts their frames side by side") {
    const fs::path folder = scratch("refine-modes");
    std::string output;
    REQUIRE(run_turntable("--builtin tube --time 1 --frames 2 --size 96x80 --backend osmesa "
                          "--refine off,pixels --wireframe --out " +
                              folder.string(),
                          output) == 0);
    INFO(output);
    const Json report = read_json(folder / "report.json");
    REQUIRE(report["clips"].size() == 2);
    CHECK(report["clips"][0]["refine"] == "off");
    CHECK(report["clips"][1]["refine"] == "pixels");
    CHECK(report["frames"] == 4);
    for (const char* mode : {"off", "pixels"}) {
        for (const char* file : {"-frame-0000.png", "-frame-0001.png", "-contact-sheet.png"})
            CHECK(fs::exists(folder / (std::string(mode) + file)));
    }
    CHECK_FALSE(fs::exists(folder / "frame-0000.png"));
    // Frame k of each mode in one row, full size.
    const Image sheet = read(folder / "contact-sheet.png");
    CHECK(sheet.width == 2 * 96);
    CHECK(sheet.height == 2 * 80);
    const Image off = read(folder / "off-frame-0001.png");
    for (int y = 0; y < 80; ++y) {
        const auto row = off.rgba.begin() + 4 * 96 * y;
        REQUIRE(std::equal(row, row + 4 * 96, sheet.rgba.begin() + 4 * 192 * (80 + y)));
    }

    CHECK(run_turntable("--refine off,off", output) == 2);
    CHECK(output.find("--refine: 'off' is named twice") != std::string::npos);
    CHECK(run_turntable("--refine sometimes", output) == 2);
    CHECK(output.find("is not off, pixels or fraction") != std::string::npos);
    CHECK(run_turntable("--refine off,pixels --anim all", output) == 2);
    CHECK(run_turntable("--refine-pixels 0", output) == 2);
    CHECK(run_turntable("--time -1", output) == 2);
    CHECK(run_turntable("--builtin cube", output) == 2);
    CHECK(run_turntable("--builtin tube model.gltf", output) == 2);
    CHECK(run_turntable("--controller rbf-bend --refine off,pixels --frames 1 --size 32x32 "
                        "--backend osmesa --out " +
                            (folder / "bend").string(),
                        output) == 1);
    CHECK(output.find("--refine with more than one mode needs a character") != std::string::npos);
    fs::remove_all(folder);
}

TEST_CASE("the turntable's deviation is 0 where every vertex follows its bones directly") {
    const fs::path folder = scratch("direct");
    latticeskin::character::CharacterOptions direct;
    direct.direct_threshold = 1e-12;  // any fitted error: the vertex follows its bones
    write_walker_bake(folder / "direct.bake", 1, direct);
    std::string output;
    REQUIRE(run_turntable(
                (folder / "direct.bake").string() + kSmall + " --out " + (folder / "out").string(),
                output) == 0);
    const Json report = read_json(folder / "out" / "report.json");
    INFO(report.dump(2));
    CHECK(report["lattice_vertex_fraction"].get<double>() < 0.05);
    CHECK(report["deviation_max"].get<double>() < 1e-5);
    fs::remove_all(folder);
}

TEST_CASE("--anim all renders every clip with its own frames and sheet, and a labelled sheet") {
    const fs::path folder = scratch("clips");
    write_walker_bake(folder / "walker.bake", 3);  // walk, walk 2, walk 3
    const fs::path out = folder / "out";
    std::string output;
    REQUIRE(run_turntable((folder / "walker.bake").string() + " --anim all" + kSmall + " --out " +
                              out.string(),
                          output) == 0);
    INFO(output);
    for (const char* prefix : {"walk-", "walk_2-", "walk_3-"}) {
        CHECK(read(out / (std::string(prefix) + "frame-0000.png")).width == 64);
        CHECK(read(out / (std::string(prefix) + "frame-0001.png")).height == 48);
        CHECK(read(out / (std::string(prefix) + "contact-sheet.png")).width == 128);
    }
    CHECK_FALSE(fs::exists(out / "frame-0000.png"));
    const Json report = read_json(out / "report.json");
    check_rendered_report(report, 2, 3);
    CHECK(report["clips"][1]["name"] == "walk 2");
    CHECK(report["clips"][2]["first_frame"] == "walk_3-frame-0000.png");
    // Three rows of two 64x48 tiles, each under a caption strip of (7 + 4) * 2 pixels whose
    // text is light grey on the sheet's dark grey.
    const Image sheet = read(out / "contact-sheet.png");
    CHECK(sheet.width == 128);
    CHECK(sheet.height == 3 * (22 + 48));
    for (int row = 0; row < 3; ++row) {
        int lit = 0;
        for (int y = row * 70; y < row * 70 + 22; ++y) {
            for (int x = 0; x < sheet.width; ++x)
                lit += sheet.rgba[std::size_t(y * sheet.width + x) * 4] > 150;
        }
        CHECK(lit > 40);  // "WALK" at scale 2 lights well over 40 pixels
    }
    fs::remove_all(folder);
}

TEST_CASE("a clip name that is not UTF-8 reaches report.json replaced, not as a crash") {
    const fs::path folder = scratch("utf8");
    write_walker_bake(folder / "walker.bake", 1, {}, "walk\xff");
    std::string output;
    REQUIRE(run_turntable((folder / "walker.bake").string() + " --anim all" + kSmall + " --out " +
                              (folder / "out").string(),
                          output) == 0);
    const Json report = read_json(folder / "out" / "report.json");
    CHECK(report["clips"][0]["name"] == "walk\xEF\xBF\xBD");  // U+FFFD
    CHECK(fs::exists(folder / "out" / "walk_-frame-0000.png"));
    fs::remove_all(folder);
}

TEST_CASE("the turntable's backdrop: a background colour, transparency, no ground") {
    const fs::path folder = scratch("backdrop");
    const std::string model = latticeskin::test::builtin_bake("default");
    std::string output;
    REQUIRE(run_turntable(model + kSmall + " --background 255,0,0 --camera fixed --out " +
                              (folder / "red").string(),
                          output) == 0);
    const Image red = read(folder / "red" / "frame-0000.png");
    CHECK(red.rgba[0] == 255);
    CHECK(red.rgba[1] == 0);
    CHECK(red.rgba[2] == 0);
    REQUIRE(run_turntable(model + kSmall + " --background transparent --no-ground --out " +
                              (folder / "clear").string(),
                          output) == 0);
    const Image clear = read(folder / "clear" / "frame-0000.png");
    int covered = 0, transparent = 0;  // MSAA leaves the body's edges partly covered
    for (std::size_t i = 3; i < clear.rgba.size(); i += 4) {
        covered += clear.rgba[i] != 0;
        transparent += clear.rgba[i] == 0;
    }
    CHECK(clear.rgba[3] == 0);
    CHECK(covered > 64 * 48 / 20);     // the default body
    CHECK(transparent > 64 * 48 / 2);  // no floor disc: most of the frame is clear
    CHECK(run_turntable("--background 1,2", output) == 2);
    CHECK(run_turntable("--camera spin", output) == 2);
    CHECK(run_turntable("--elevation 120", output) == 2);
    fs::remove_all(folder);
}

TEST_CASE("--camera fixed: a still model's frames are identical, the orbit's are not") {
    const fs::path folder = scratch("camera");
    write_walker_bake(folder / "still.bake", 0);
    write_walker_bake(folder / "walker.bake");
    const std::string frames = " --frames 3 --size 64x48 --backend osmesa --out ";
    std::string output;
    const auto render = [&](const std::string& model, const std::string& arguments,
                            const std::string& out) {
        INFO(model, arguments);
        REQUIRE(
            run_turntable((folder / model).string() + arguments + frames + (folder / out).string(),
                          output) == 0);
        std::vector<Image> images;
        for (const char* frame : {"frame-0000.png", "frame-0001.png", "frame-0002.png"})
            images.push_back(read(folder / out / frame));
        return images;
    };
    const auto changed = [](const Image& a, const Image& b) {
        int pixels = 0;
        for (std::size_t i = 0; i < a.rgba.size(); i += 4)
            pixels += !std::equal(&a.rgba[i], &a.rgba[i] + 4, &b.rgba[i]);
        return pixels;
    };
    // Nothing moves: the model, the ground, the background and the camera stand still.
    const std::vector<Image> fixed = render("still.bake", " --camera fixed", "fixed");
    CHECK(changed(fixed[0], fixed[1]) == 0);
    CHECK(changed(fixed[0], fixed[2]) == 0);
    // The default orbit turns the camera a third of a turn a frame: the model looks otherwise.
    const std::vector<Image> orbit = render("still.bake", "", "orbit");
    CHECK(changed(orbit[0], fixed[0]) == 0);  // the first frame is the fixed camera's
    CHECK(changed(orbit[0], orbit[1]) > 64 * 48 / 50);
    CHECK(changed(orbit[0], orbit[2]) > 64 * 48 / 50);

    // A clip under the fixed camera: the model moves, the backdrop (background and ground)
    // where the model is in neither frame does not. Where the model is: the same run with a
    // transparent background and no ground, whose alpha is 0 only off the model.
    const std::vector<Image> walking = render("walker.bake", " --camera fixed", "walking");
    const std::vector<Image> alone =
        render("walker.bake", " --camera fixed --background transparent --no-ground", "alone");
    for (int f = 1; f < 3; ++f) {
        CAPTURE(f);
        CHECK(changed(walking[0], walking[f]) > 0);
        int backdrop = 0, moved = 0;
        for (std::size_t i = 0; i < walking[0].rgba.size(); i += 4) {
            if (alone[0].rgba[i + 3] != 0 || alone[f].rgba[i + 3] != 0) continue;
            ++backdrop;
            moved += !std::equal(&walking[0].rgba[i], &walking[0].rgba[i] + 4, &walking[f].rgba[i]);
        }
        CHECK(backdrop > 64 * 48 / 2);
        CHECK(moved == 0);
    }
    fs::remove_all(folder);
}

TEST_CASE("--panels puts the shaded, cage and wireframe frames of separate runs side by side") {
    const fs::path folder = scratch("panels");
    std::string output;
    const std::string common = latticeskin::test::builtin_bake("default") + kSmall + " --out ";
    REQUIRE(run_turntable(common + (folder / "panels").string() + " --panels", output) == 0);
    REQUIRE(run_turntable(common + (folder / "shaded").string(), output) == 0);
    REQUIRE(run_turntable(common + (folder / "cage").string() + " --cage", output) == 0);
    REQUIRE(run_turntable(common + (folder / "wireframe").string() + " --wireframe", output) == 0);
    for (const char* frame : {"frame-0000.png", "frame-0001.png"}) {
        const Image panels = read(folder / "panels" / frame);
        const Image parts[3] = {read(folder / "shaded" / frame), read(folder / "cage" / frame),
                                read(folder / "wireframe" / frame)};
        REQUIRE(panels.width == 3 * parts[0].width);
        REQUIRE(panels.height == parts[0].height);
        for (int p = 0; p < 3; ++p) {
            std::size_t differing = 0;
            for (int y = 0; y < panels.height; ++y) {
                for (int x = 0; x < parts[p].width; ++x) {
                    for (int c = 0; c < 4; ++c) {
                        const std::size_t in_panels =
                            (std::size_t(y) * panels.width + p * parts[p].width + x) * 4 + c;
                        const std::size_t in_part = (std::size_t(y) * parts[p].width + x) * 4 + c;
                        differing += panels.rgba[in_panels] != parts[p].rgba[in_part];
                    }
                }
            }
            CHECK_MESSAGE(differing == 0, frame, " panel ", p);
        }
        // The three differ from one another: the cage and the wireframe are drawn.
        CHECK(parts[0].rgba != parts[1].rgba);
        CHECK(parts[0].rgba != parts[2].rgba);
    }
    fs::remove_all(folder);
}

TEST_CASE("--compare reports 0 changed pixels against its own output, the count edited") {
    const fs::path folder = scratch("compare");
    const std::string model = latticeskin::test::builtin_bake("default");
    const std::string first = (folder / "first").string();
    std::string output;
    REQUIRE(run_turntable(model + kSmall + " --out " + first, output) == 0);
    CHECK(run_turntable(
              model + kSmall + " --compare " + first + " --out " + (folder / "again").string(),
              output) == 0);
    INFO(output);
    Json report = read_json(folder / "again" / "report.json");
    CHECK(report["clips"][0]["changed_pixels"] == Json::array({0, 0}));

    // 37 pixels of the reference's second frame, their red channel moved by 10.
    Image edited = read(folder / "first" / "frame-0001.png");
    for (int p = 0; p < 37; ++p) {
        std::uint8_t& r = edited.rgba[std::size_t(p * 53) * 4];
        r = r <= 245 ? std::uint8_t(r + 10) : std::uint8_t(r - 10);
    }
    REQUIRE(latticeskin::demo::write_png(folder / "first" / "frame-0001.png", edited).ok());
    CHECK(run_turntable(
              model + kSmall + " --compare " + first + " --out " + (folder / "again").string(),
              output) == 1);
    CHECK(output.find("1 frames differ from " + first) != std::string::npos);
    report = read_json(folder / "again" / "report.json");
    CHECK(report["clips"][0]["changed_pixels"] == Json::array({0, 37}));
    CHECK(report["compare"]["frames_past_max_changed_pixels"] == 1);
    // Within the tolerance, or within the allowed count: success.
    CHECK(run_turntable(model + kSmall + " --compare " + first + " --tolerance 10 --out " +
                            (folder / "again").string(),
                        output) == 0);
    CHECK(read_json(folder / "again" / "report.json")["clips"][0]["changed_pixels"] ==
          Json::array({0, 0}));
    CHECK(run_turntable(model + kSmall + " --compare " + first + " --max-changed-pixels 37 --out " +
                            (folder / "again").string(),
                        output) == 0);
    // A different size cannot be compared: the model fails, naming the reference frame.
    CHECK(run_turntable(model + " --frames 2 --size 32x32 --backend osmesa --compare " + first +
                            " --out " + (folder / "small").string(),
                        output) == 1);
    CHECK(output.find("frame-0000.png: a 32x32 image against a 64x48 one") != std::string::npos);
    CHECK(run_turntable(model + kSmall + " --compare " + first + " --out " + first, output) == 2);
    fs::remove_all(folder);
}

TEST_CASE("a turntable batch over the shared models, one broken, gives every sheet and report") {
    LATTICESKIN_REQUIRE_SHARED(shared_root);
    const fs::path shared = shared_root / "assets/gltf";
    const fs::path folder = scratch("shared");
    write_broken_gltf(folder / "Broken.gltf");
    std::vector<std::string> stems;
    {
        std::ofstream list(folder / "list.txt");
        for (const fs::directory_entry& entry : fs::directory_iterator(shared)) {
            const fs::path gltf =
                entry.path() / "glTF" / (entry.path().filename().string() + ".gltf");
            if (!fs::exists(gltf)) continue;
            list << gltf.string() << "\n";
            stems.push_back(entry.path().filename().string());
        }
        list << (folder / "Broken.gltf").string() << "\n";
    }
    REQUIRE(stems.size() >= 5);
    std::string output;
    const fs::path out = folder / "out";
    CHECK(run_turntable(
              "--list " + (folder / "list.txt").string() + kSmall + " --out " + out.string(),
              output) == 1);
    INFO(output);
    for (const std::string& stem : stems) {
        INFO(stem);
        CHECK(read(out / stem / "contact-sheet.png").width > 0);
        check_rendered_report(read_json(out / stem / "report.json"), 2, 1);
    }
    const Json broken = read_json(out / "Broken" / "report.json");
    CHECK(broken["failed"] == true);
    CHECK(broken["error"].get<std::string>().find("Broken.gltf") != std::string::npos);
    // The summary and every failure line, on their own (a log this long is cut in CI's excerpt).
    std::string summary;
    for (std::size_t begin = 0; begin < output.size();) {
        const std::size_t end = std::min(output.find('\n', begin), output.size());
        const std::string line = output.substr(begin, end - begin);
        if (line.rfind("batch: ", 0) == 0 || line.find("failed") != std::string::npos)
            summary += line + "\n";
        begin = end + 1;
    }
    INFO("summary lines:\n" << summary);
    CHECK(summary.find("batch: " + std::to_string(stems.size() + 1) + " models, " +
                       std::to_string(stems.size()) + " rendered, 1 failed\n") !=
          std::string::npos);
    fs::remove_all(folder);
}

TEST_CASE("--animated webp writes each clip as an animated WebP that webpmux reads") {
    const std::string webpmux = LATTICESKIN_WEBPMUX;
    REQUIRE_MESSAGE(!webpmux.empty(), "webpmux not found (the webp package, scripts/install-deps)");
    const fs::path folder = scratch("webp");
    write_walker_bake(folder / "walker.bake", 2);  // walk, walk 2
    const fs::path out = folder / "out";
    std::string output;
    REQUIRE(run_turntable((folder / "walker.bake").string() +
                              " --anim all --animated webp --frames 3 --size 64x48 "
                              "--backend osmesa --out " +
                              out.string(),
                          output) == 0);
    INFO(output);
    const Json report = read_json(out / "report.json");
    for (const char* clip : {"walk-animation.webp", "walk_2-animation.webp"}) {
        const fs::path info = folder / "info.txt";
        const std::string command =
            webpmux + " -info " + (out / clip).string() + " > " + info.string() + " 2>&1";
        REQUIRE(std::system(command.c_str()) == 0);
        std::ifstream file(info);
        const std::string text((std::istreambuf_iterator<char>(file)),
                               std::istreambuf_iterator<char>());
        INFO(text);
        CHECK(text.find("Canvas size: 64 x 48") != std::string::npos);
        CHECK(text.find("Number of frames: 3") != std::string::npos);
    }
    CHECK(report["clips"][1]["animated"] == "walk_2-animation.webp");
    fs::remove_all(folder);
}

#ifdef LATTICESKIN_INSPECT
TEST_CASE("the turntable's deviation is latticeskin-inspect's, lattice against lbs, on CesiumMan") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    const fs::path model = shared / "assets/gltf/CesiumMan/glTF/CesiumMan.gltf";
    const fs::path folder = scratch("inspect");
    std::string output;
    REQUIRE(run_turntable(model.string() + " --frames 4 --size 64x48 --backend osmesa --out " +
                              (folder / "out").string(),
                          output) == 0);
    const Json report = read_json(folder / "out" / "report.json");
    const double duration = report["clips"][0]["duration_s"].get<double>();
    std::string times;
    for (int f = 0; f < 4; ++f) {
        char time[32];
        std::snprintf(time, sizeof time, "%s%.17g", f == 0 ? "" : ",", f * (duration / 4));
        times += time;
    }
    const auto dump = [&](const char* mode) {
        const fs::path file = folder / (std::string(mode) + ".json");
        const std::string command = std::string(LATTICESKIN_INSPECT) + " " + model.string() +
                                    " --anim 0 --times " + times + " --mode " + mode + " > " +
                                    file.string();
        REQUIRE(std::system(command.c_str()) == 0);
        return read_json(file);
    };
    const Json lbs = dump("lbs"), lattice = dump("lattice");
    // Positions of the skinned meshes at time t, flattened.
    const auto positions = [](const Json& times, std::size_t t) {
        std::vector<double> out;
        for (const Json& mesh : times["times"][t]["meshes"]) {
            if (!mesh["skinned"].get<bool>()) continue;
            for (const Json& value : mesh["positions"])
                out.push_back(value.get<double>());
        }
        return out;
    };
    const std::vector<double> first = positions(lbs, 0);
    REQUIRE(first.size() % 3 == 0);
    double low[3] = {1e300, 1e300, 1e300}, high[3] = {-1e300, -1e300, -1e300};
    for (std::size_t i = 0; i < first.size(); ++i) {
        low[i % 3] = std::min(low[i % 3], first[i]);
        high[i % 3] = std::max(high[i % 3], first[i]);
    }
    const double diagonal = std::hypot(high[0] - low[0], high[1] - low[1], high[2] - low[2]);
    double largest = 0.0, sum_sq = 0.0;
    std::size_t count = 0;
    for (std::size_t t = 0; t < 4; ++t) {
        const std::vector<double> a = positions(lbs, t), b = positions(lattice, t);
        REQUIRE(a.size() == b.size());
        for (std::size_t v = 0; v < a.size(); v += 3) {
            const double d =
                std::hypot(a[v] - b[v], a[v + 1] - b[v + 1], a[v + 2] - b[v + 2]) / diagonal;
            largest = std::max(largest, d);
            sum_sq += d * d;
            ++count;
        }
    }
    INFO(report.dump(2));
    CHECK(report["deviation_max"].get<double>() == doctest::Approx(largest).epsilon(1e-6));
    CHECK(report["deviation_rms"].get<double>() ==
          doctest::Approx(std::sqrt(sum_sq / double(count))).epsilon(1e-6));
    fs::remove_all(folder);
}
#endif
