// latticeskin-turntable: renders a scene offscreen (no display) while the camera orbits it once
// and its animation plays one loop; writes frame-NNNN.png and contact-sheet.png into the output
// folder (an empty one, or one an earlier run wrote, whose frames it removes first). With no
// MODEL it renders the embedded default asset (the procedural walker).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <latticeskin/cli/cli.h>
#include <latticeskin/demo/image.h>
#include <latticeskin/demo/scene.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/offscreen/context.h>

using namespace latticeskin;

namespace {

constexpr const char* kUsage =
    "usage: latticeskin-turntable [MODEL.gltf|.glb|.bake] [--anim NAME|INDEX] [--frames N (36)]\n"
    "                             [--size WxH (512x512)] [--out DIR (out/turntable)]\n"
    "                             [--backend auto|osmesa|egl] [--ffd-path uniform|texture|buffer]\n"
    "                             [--cage] [--wireframe] [--controller rbf-bend|jiggle|fem]\n"
    "                             [--msaa N (4; 0 or 1: off)]\n"
    "With no MODEL: the built-in default asset (a procedural walker). --controller rbf-bend\n"
    "renders Table 1's bending cube and bookcase instead; jiggle layers a mass-spring on the\n"
    "model's skeleton, fem a finite-element body retargeted to its lattice. The output folder\n"
    "must be empty, or hold an earlier run's output (marked by its .latticeskin-turntable file),\n"
    "whose frames and contact sheet are removed first.\n" LATTICESKIN_CLI_EXIT_STATUS_HELP;

// In the output folder: marks it as written by the turntable, so that a later run may remove
// the frames it finds there.
constexpr const char* kMarker = ".latticeskin-turntable";

struct Options {
    demo::SceneOptions scene;
    int frames = 36;
    int width = 512;
    int height = 512;
    std::filesystem::path out = "out/turntable";
    offscreen::Backend backend = offscreen::Backend::automatic;
    std::optional<gl::FfdPath> ffd_path;
    bool cage = false;
    bool wireframe = false;
    int samples = offscreen::kDefaultSamples;
};

int usage_error(const std::string& message) {
    return cli::usage_error("latticeskin-turntable", message, kUsage);
}

int fail(const std::string& message) {
    std::fprintf(stderr, "latticeskin-turntable: %s\n", message.c_str());
    return cli::exit_failure;
}

void print_warning(void*, LogLevel level, std::string_view message) {
    std::fprintf(stderr, "latticeskin-turntable: %s: %.*s\n", to_string(level),
                 static_cast<int>(message.size()), message.data());
}

// Returns an exit code when the arguments say to stop (error or --help).
std::optional<int> parse(int argc, char** argv, Options& options) {
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const auto value = [&]() -> std::optional<std::string> {
            if (i + 1 == argc) return std::nullopt;
            return std::string(argv[++i]);
        };
        if (cli::is_help(arg)) {
            std::printf("%s", kUsage);
            return 0;
        } else if (arg == "--cage") {
            options.cage = true;
        } else if (arg == "--wireframe") {
            options.wireframe = true;
        } else if (arg == "--frames" || arg == "--size" || arg == "--out" || arg == "--backend" ||
                   arg == "--ffd-path" || arg == "--anim" || arg == "--controller" ||
                   arg == "--msaa") {
            const std::optional<std::string> v = value();
            if (!v) return usage_error(arg + " needs a value");
            if (arg == "--frames") {
                char* end = nullptr;
                const long frames = std::strtol(v->c_str(), &end, 10);
                if (*end != '\0' || frames < 1 || frames > 10000)
                    return usage_error("--frames: '" + *v + "' is not 1..10000");
                options.frames = static_cast<int>(frames);
            } else if (arg == "--size") {
                int w = 0, h = 0;
                char tail = 0;
                if (std::sscanf(v->c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 ||
                    w > 8192 || h > 8192) {
                    return usage_error("--size: '" + *v + "' is not WxH with 16..8192 each");
                }
                options.width = w;
                options.height = h;
            } else if (arg == "--out") {
                options.out = *v;
            } else if (arg == "--backend") {
                const std::optional<offscreen::Backend> backend = offscreen::parse_backend(*v);
                if (!backend)
                    return usage_error("--backend: '" + *v + "' is not auto, osmesa or egl");
                options.backend = *backend;
            } else if (arg == "--ffd-path") {
                options.ffd_path = gl::parse_ffd_path(*v);
                if (!options.ffd_path)
                    return usage_error("--ffd-path: '" + *v +
                                       "' is not uniform, texture or buffer");
            } else if (arg == "--msaa") {
                char* end = nullptr;
                const long samples = std::strtol(v->c_str(), &end, 10);
                if (*end != '\0' || samples < 0 || samples > 64)
                    return usage_error("--msaa: '" + *v + "' is not 0..64");
                options.samples = static_cast<int>(samples);
            } else if (arg == "--anim") {
                options.scene.animation = *v;
            } else {
                const std::optional<demo::SceneController> controller = demo::parse_controller(*v);
                if (!controller)
                    return usage_error("--controller: '" + *v + "' is not rbf-bend, jiggle or fem");
                options.scene.controller = *controller;
            }
        } else if (!arg.empty() && arg[0] != '-' && !options.scene.model) {
            options.scene.model = arg;
        } else {
            return usage_error("unknown argument '" + arg + "'");
        }
    }
    return std::nullopt;
}

std::string frame_name(int frame) {
    char name[32];
    std::snprintf(name, sizeof name, "frame-%04d.png", frame);
    return name;
}

// frame-NNNN.png or contact-sheet.png: what a run writes besides the marker.
bool is_output_file(const std::string& name) {
    if (name == "contact-sheet.png") return true;
    return name.size() == 14 && name.starts_with("frame-") && name.ends_with(".png") &&
           std::all_of(name.begin() + 6, name.begin() + 10,
                       [](char c) { return c >= '0' && c <= '9'; });
}

// Creates the output folder, or empties what an earlier run wrote into it, or refuses a
// non-empty folder the turntable did not write; marks it as the turntable's. Returns what it
// removed, for the log (empty when nothing).
Result<std::string> prepare_output_folder(const std::filesystem::path& out) {
    std::error_code error;
    std::filesystem::create_directories(out, error);
    if (error)
        return io_error(out.string() + ": cannot create the output folder: " + error.message());
    if (access(out.c_str(), W_OK) != 0)
        return io_error(out.string() + ": the output folder is not writable");
    std::vector<std::filesystem::path> ours;
    bool empty = true;
    for (const std::filesystem::directory_entry& entry :
         std::filesystem::directory_iterator(out, error)) {
        empty = false;
        if (is_output_file(entry.path().filename().string())) ours.push_back(entry.path());
    }
    if (error)
        return io_error(out.string() + ": cannot list the output folder: " + error.message());
    if (!empty && !std::filesystem::exists(out / kMarker)) {
        return io_error(out.string() +
                        ": the output folder is not empty and was not written by "
                        "latticeskin-turntable (it has no " +
                        kMarker + "): choose another --out or empty it");
    }
    for (const std::filesystem::path& path : ours) {
        if (!std::filesystem::remove(path, error))
            return io_error(path.string() +
                            ": cannot remove an earlier run's file: " + error.message());
    }
    if (FILE* marker = std::fopen((out / kMarker).c_str(), "w")) {
        std::fputs("frames and the contact sheet of latticeskin-turntable\n", marker);
        std::fclose(marker);
    } else {
        return io_error((out / kMarker).string() + ": cannot write");
    }
    if (ours.empty()) return std::string();
    return format("removed %zu files of an earlier run (frame-NNNN.png, contact-sheet.png) from %s",
                  ours.size(), out.c_str());
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
    Options options;
    if (const std::optional<int> code = parse(argc, argv, options)) return *code;
    options.scene.log = LogSink{print_warning, nullptr};

    const Result<std::string> removed = prepare_output_folder(options.out);
    if (!removed) return fail(removed.status().message());
    if (!removed->empty()) std::printf("output: %s\n", removed->c_str());

    Result<offscreen::Context> context =
        offscreen::Context::create(options.backend, options.width, options.height, options.samples);
    if (!context) return fail(context.status().message());
    gl::RendererOptions renderer_options;
    renderer_options.ffd_path = options.ffd_path;
    Result<gl::Renderer> renderer =
        gl::Renderer::create(context->get_proc_address(), renderer_options);
    if (!renderer) return fail(renderer.status().message());
    // Destroyed before the renderer and the context (GL objects need their context).
    Result<demo::Stage> stage = demo::Stage::create(*renderer);
    if (!stage) return fail(stage.status().message());
    const auto setup_start = std::chrono::steady_clock::now();
    Result<std::unique_ptr<demo::Scene>> created = demo::create_scene(*renderer, options.scene);
    if (!created) return fail(created.status().message());
    demo::Scene& scene = **created;
    const double setup_seconds = seconds_since(setup_start);
    Result<lattice::AabbF> framing =
        demo::animation_bounds(scene, static_cast<std::uint32_t>(options.frames));
    if (!framing) return fail(framing.status().message());

    const float aspect = static_cast<float>(options.width) / static_cast<float>(options.height);
    const double step = scene.duration() / options.frames;
    demo::SceneDraw draw;
    draw.cage = options.cage;
    draw.wireframe = options.wireframe;
    const gl::GlFunctions& gl = context->gl();
    std::vector<demo::Image> frames;
    double update_seconds = 0, render_seconds = 0;
    std::uint32_t most_triangles = 0;
    demo::SceneStats last;
    cli::Progress progress("latticeskin-turntable: frames", options.frames);
    const auto started = std::chrono::steady_clock::now();
    for (int f = 0; f < options.frames; ++f) {
        demo::Orbit orbit;
        orbit.yaw += 6.2831853f * static_cast<float>(f) / static_cast<float>(options.frames);
        const auto update_start = std::chrono::steady_clock::now();
        Status status = scene.update(f * step, f == 0 ? 0.0 : step);
        update_seconds += seconds_since(update_start);
        const auto render_start = std::chrono::steady_clock::now();
        context->bind_framebuffer();
        if (status) status = stage->draw(*renderer, scene, *framing, orbit, aspect, draw);
        if (!status) return fail(status.message());
        gl.Finish();
        render_seconds += seconds_since(render_start);
        last = scene.stats();
        most_triangles = std::max(most_triangles, last.triangles());
        frames.push_back(context->read_pixels());
        status = demo::write_png(options.out / frame_name(f), frames.back());
        if (!status) return fail(status.message());
        progress.update(f + 1);
    }
    const double total_seconds = seconds_since(started);
    const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(options.frames))));
    Result<demo::Image> sheet = demo::contact_sheet(frames, columns, std::min(options.width, 256));
    if (!sheet) return fail(sheet.status().message());
    const std::filesystem::path sheet_path = options.out / "contact-sheet.png";
    Status status = demo::write_png(sheet_path, *sheet);
    if (!status) return fail(status.message());

    std::printf("scene: %s\n", scene.description().c_str());
    std::printf("animation: %s (%.2f s, one loop over %d frames)\n",
                scene.animation_name(scene.animation()).c_str(), scene.duration(), options.frames);
    std::printf(
        "last frame: %u vertices, %u triangles: %u FFD, %u blend, %u LBS, %u rigid "
        "(%u draw calls); at most %u triangles in a frame\n",
        last.vertices, last.triangles(), last.lattice_triangles, last.blend_triangles,
        last.direct_triangles, last.rigid_triangles, last.draw_calls, most_triangles);
    std::printf("GL: %s\n", context->description().c_str());
    std::printf(
        "FFD path: %s (%s)\n", gl::to_string(renderer->ffd_path()),
        options.ffd_path ? "--ffd-path" : "the fastest path matching the uniform reference");
    std::printf("frames: %s ... %s (%d)\n", (options.out / frame_name(0)).c_str(),
                (options.out / frame_name(options.frames - 1)).c_str(), options.frames);
    std::printf("contact sheet: %s\n", sheet_path.c_str());
    std::printf("set-up: %.0f ms (import or build, character set-up, GPU buffers)\n",
                setup_seconds * 1e3);
    std::printf(
        "average frame time: %.1f ms (%.1f ms animation, controllers, refinement and upload; "
        "%.1f ms to render %dx%d), %.1f ms with readback and PNG writing\n",
        (update_seconds + render_seconds) * 1e3 / options.frames,
        update_seconds * 1e3 / options.frames, render_seconds * 1e3 / options.frames, options.width,
        options.height, total_seconds * 1e3 / options.frames);
    return 0;
}
