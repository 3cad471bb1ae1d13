// latticeskin-turntable: renders models offscreen (no display) while the camera orbits each
// once and its animation plays one loop (or every animation, --anim all); writes the frames, a
// contact sheet per clip and report.json into the output folder, one folder per model in a
// batch. With no MODEL it renders the embedded default asset (the procedural body).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <latticeskin/cli/cli.h>
#include <latticeskin/demo/character_scene.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gl/renderer.h>
#include <latticeskin/offscreen/context.h>

#include "inputs.h"
#include "render.h"

using namespace latticeskin;

namespace {

constexpr const char* kUsage =
    "usage: latticeskin-turntable [MODEL|FOLDER ...] [--list FILE] [--out DIR (out/turntable)]\n"
    "         [--anim NAME|INDEX|all] [--frames N (36)] [--size WxH (512x512)] [--animated webp]\n"
    "         [--camera orbit|fixed] [--elevation DEG (12.6)] [--no-ground]\n"
    "         [--background R,G,B[,A]|transparent]\n"
    "         [--compare DIR [--tolerance N (0)] [--max-changed-pixels N (0)]]\n"
    "         [--backend auto|osmesa|egl] [--ffd-path uniform|texture|buffer]\n"
    "         [--cage] [--wireframe] [--panels] [--controller rbf-bend|jiggle|fem]\n"
    "         [--msaa N (4; 0 or 1: off)] [--builtin default|tube] [--time T (0)]\n"
    "         [--refine MODE[,MODE...] (pixels)] [--refine-pixels P (1)]\n"
    "MODEL: a .gltf, .glb or .bake file; a FOLDER contributes its .gltf, .glb and .bake files\n"
    "(sorted); --list FILE one path per line. One MODEL writes into --out itself; a batch (more\n"
    "than one model, a folder or a list) writes OUT/<file stem>/ per model (a stem already taken\n"
    "gets -2, -3, ...), goes on past a model that fails and names every failed one at the end.\n"
    "Each folder gets frame-NNNN.png, contact-sheet.png and report.json; with --anim all every\n"
    "clip's frames and sheet are prefixed by its name (<clip>-frame-NNNN.png,\n"
    "<clip>-contact-sheet.png) and contact-sheet.png shows every clip under its name.\n"
    "--animated webp also writes each clip's frames as animation.webp (looping, real time).\n"
    "--panels draws every frame three times side by side: shaded, with its lattice cage, and\n"
    "with its wireframe (where the refinement subdivides the bending joints).\n"
    "With no MODEL: the built-in default asset (a procedural body), or --builtin tube the\n"
    "bending tube (one joint bending from 0 to 90 degrees at T = 1 s and back). --time T starts\n"
    "the loop at T seconds (--frames 1 --time T: the pose at T).\n"
    "--refine: how a character refines (MODE off, pixels: a threshold of --refine-pixels P\n"
    "pixels on screen, from the camera each frame, or fraction: the asset's threshold as a\n"
    "fraction of its size); each pass settles its first frame's refinement before rendering.\n"
    "With several modes (e.g. off,pixels) each is rendered in turn (files prefixed by the mode,\n"
    "<mode>-frame-NNNN.png, <mode>-contact-sheet.png) and contact-sheet.png puts the modes'\n"
    "frames side by side. The refinement's time per frame and share of the frame are printed\n"
    "and in report.json (refinement_ms, refinement_share per clip). --controller rbf-bend\n"
    "renders Table 1's bending cube and bookcase instead; jiggle layers a mass-spring on the\n"
    "model's skeleton, fem a finite-element body retargeted to its lattice. --camera fixed keeps\n"
    "the camera still. --compare DIR compares every frame with the file of the same name in DIR\n"
    "(an earlier run's --out), counting pixels with a channel differing by more than\n"
    "--tolerance. An output folder must be empty or hold an earlier run's output (marked by its\n"
    ".latticeskin-turntable file), whose frames, sheets, animations and report.json go first.\n"
    "A model that fails, or a frame with more changed pixels than --max-changed-pixels, is a\n"
    "failure.\n" LATTICESKIN_CLI_EXIT_STATUS_HELP;

struct Options {
    turntable::RenderOptions render;
    std::vector<std::string> models;
    std::optional<std::filesystem::path> list;
    std::filesystem::path out = "out/turntable";
    offscreen::Backend backend = offscreen::Backend::automatic;
    std::optional<gl::FfdPath> ffd_path;
    int samples = offscreen::kDefaultSamples;  // MSAA samples per pixel (0 or 1: off)
};

int usage_error(const std::string& message) {
    return cli::usage_error("latticeskin-turntable", message, kUsage);
}

int fail(const std::string& message) {
    std::fprintf(stderr, "latticeskin-turntable: %s\n", message.c_str());
    return cli::exit_failure;
}

std::optional<long> parse_integer(const std::string& text, long low, long high) {
    char* end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || value < low || value > high) return std::nullopt;
    return value;
}

// "R,G,B" or "R,G,B,A" (0..255 each) or "transparent".
std::optional<glm::vec4> parse_background(const std::string& text) {
    if (text == "transparent") return glm::vec4(0.0f);
    int c[4] = {0, 0, 0, 255};
    char tail = 0;
    const int n = std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &c[0], &c[1], &c[2], &c[3], &tail);
    if (n != 3 && n != 4) return std::nullopt;
    for (const int v : c) {
        if (v < 0 || v > 255) return std::nullopt;
    }
    return glm::vec4(c[0], c[1], c[2], c[3]) / 255.0f;
}

// Returns an exit code when the arguments say to stop (error or --help).
std::optional<int> parse(int argc, char** argv, Options& options) {
    turntable::RenderOptions& render = options.render;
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
            render.cage = true;
        } else if (arg == "--wireframe") {
            render.wireframe = true;
        } else if (arg == "--panels") {
            render.panels = true;
        } else if (arg == "--no-ground") {
            render.backdrop.ground = false;
        } else if (arg == "--frames" || arg == "--size" || arg == "--out" || arg == "--backend" ||
                   arg == "--ffd-path" || arg == "--anim" || arg == "--controller" ||
                   arg == "--list" || arg == "--camera" || arg == "--elevation" ||
                   arg == "--background" || arg == "--compare" || arg == "--tolerance" ||
                   arg == "--max-changed-pixels" || arg == "--animated" || arg == "--msaa" ||
                   arg == "--refine" || arg == "--refine-pixels" || arg == "--time" ||
                   arg == "--builtin") {
            const std::optional<std::string> v = value();
            if (!v) return usage_error(arg + " needs a value");
            if (arg == "--frames") {
                const std::optional<long> frames = parse_integer(*v, 1, 10000);
                if (!frames) return usage_error("--frames: '" + *v + "' is not 1..10000");
                render.frames = static_cast<int>(*frames);
            } else if (arg == "--size") {
                int w = 0, h = 0;
                char tail = 0;
                if (std::sscanf(v->c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 ||
                    w > 8192 || h > 8192) {
                    return usage_error("--size: '" + *v + "' is not WxH with 16..8192 each");
                }
                render.width = w;
                render.height = h;
            } else if (arg == "--out") {
                options.out = *v;
            } else if (arg == "--list") {
                options.list = *v;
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
                render.all_clips = *v == "all";
                render.scene.animation = render.all_clips ? std::nullopt : std::optional(*v);
            } else if (arg == "--camera") {
                if (*v != "orbit" && *v != "fixed")
                    return usage_error("--camera: '" + *v + "' is not orbit or fixed");
                render.camera =
                    *v == "orbit" ? turntable::CameraMotion::orbit : turntable::CameraMotion::fixed;
            } else if (arg == "--elevation") {
                char* end = nullptr;
                const double degrees = std::strtod(v->c_str(), &end);
                if (v->empty() || *end != '\0' || !(degrees >= -89.0 && degrees <= 89.0))
                    return usage_error("--elevation: '" + *v + "' is not -89..89 degrees");
                render.elevation = static_cast<float>(degrees * 3.14159265358979 / 180.0);
            } else if (arg == "--background") {
                const std::optional<glm::vec4> background = parse_background(*v);
                if (!background) {
                    return usage_error("--background: '" + *v +
                                       "' is not R,G,B[,A] (0..255 each) or transparent");
                }
                render.backdrop.background = *background;
            } else if (arg == "--refine") {
                render.refine.clear();
                for (std::size_t begin = 0; begin <= v->size();) {
                    const std::size_t end = std::min(v->find(',', begin), v->size());
                    const std::string name = v->substr(begin, end - begin);
                    const std::optional<character::RefinementLod::Mode> mode =
                        demo::parse_refinement_mode(name);
                    if (!mode)
                        return usage_error("--refine: '" + name +
                                           "' is not off, pixels or fraction");
                    if (std::find(render.refine.begin(), render.refine.end(), *mode) !=
                        render.refine.end())
                        return usage_error("--refine: '" + name + "' is named twice");
                    render.refine.push_back(*mode);
                    begin = end + 1;
                }
            } else if (arg == "--refine-pixels" || arg == "--time") {
                char* end = nullptr;
                const double number = std::strtod(v->c_str(), &end);
                if (arg == "--refine-pixels") {
                    if (v->empty() || *end != '\0' || !(number > 0.0 && number <= 1e6))
                        return usage_error("--refine-pixels: '" + *v + "' is not above 0 (pixels)");
                    render.refine_pixels = number;
                } else {
                    if (v->empty() || *end != '\0' || !(number >= 0.0 && number <= 1e6))
                        return usage_error("--time: '" + *v + "' is not 0..1e6 seconds");
                    render.start_time = number;
                }
            } else if (arg == "--builtin") {
                const std::optional<procedural::BuiltinModel> builtin =
                    procedural::parse_builtin_model(*v);
                if (!builtin) return usage_error("--builtin: '" + *v + "' is not default or tube");
                render.scene.builtin = *builtin;
            } else if (arg == "--animated") {
                if (*v != "webp") return usage_error("--animated: '" + *v + "' is not webp");
                render.animated_webp = true;
            } else if (arg == "--compare") {
                render.compare = *v;
            } else if (arg == "--tolerance") {
                const std::optional<long> tolerance = parse_integer(*v, 0, 255);
                if (!tolerance) return usage_error("--tolerance: '" + *v + "' is not 0..255");
                render.tolerance = static_cast<int>(*tolerance);
            } else if (arg == "--max-changed-pixels") {
                const std::optional<long> most = parse_integer(*v, 0, 1L << 40);
                if (!most) return usage_error("--max-changed-pixels: '" + *v + "' is not >= 0");
                render.max_changed_pixels = static_cast<std::uint64_t>(*most);
            } else {
                const std::optional<demo::SceneController> controller = demo::parse_controller(*v);
                if (!controller)
                    return usage_error("--controller: '" + *v + "' is not rbf-bend, jiggle or fem");
                render.scene.controller = *controller;
            }
        } else if (!arg.empty() && arg[0] != '-') {
            options.models.push_back(arg);
        } else {
            return usage_error("unknown argument '" + arg + "'");
        }
    }
    if (render.refine.size() > 1 && render.all_clips)
        return usage_error("--refine with several modes renders one clip: not with --anim all");
    if (render.scene.builtin != procedural::BuiltinModel::default_asset &&
        (!options.models.empty() || options.list))
        return usage_error("--builtin renders a built-in model: no MODEL or --list");
    if (render.compare) {
        std::error_code error;
        if (std::filesystem::equivalent(*render.compare, options.out, error))
            return usage_error("--compare: '" + render.compare->string() +
                               "' is the output folder: compare against an earlier run's");
    }
    return std::nullopt;
}

// One model's output folder: --out itself for a single model, --out/<stem> in a batch.
struct Job {
    std::optional<std::filesystem::path> model;  // none: the default asset
    std::filesystem::path out;
    std::optional<std::filesystem::path> compare;
};

int run(int argc, char** argv) {
    Options options;
    if (const std::optional<int> code = parse(argc, argv, options)) return *code;

    // A batch: more than one model, or any folder or list (even of one model).
    bool batch = options.list.has_value() || options.models.size() > 1;
    for (const std::string& model : options.models) {
        std::error_code error;
        batch |= std::filesystem::is_directory(model, error);
    }
    std::vector<Job> jobs;
    if (options.models.empty() && !options.list) {
        jobs.push_back({std::nullopt, options.out, options.render.compare});
    } else {
        Result<std::vector<turntable::Input>> inputs =
            turntable::expand_inputs(options.models, options.list);
        if (!inputs) return fail(inputs.status().message());
        for (const turntable::Input& input : *inputs) {
            Job job{input.model, batch ? options.out / input.stem : options.out,
                    options.render.compare};
            if (batch && job.compare) *job.compare /= input.stem;
            jobs.push_back(std::move(job));
        }
    }

    Result<offscreen::Context> context = offscreen::Context::create(
        options.backend, options.render.width, options.render.height, options.samples);
    if (!context) return fail(context.status().message());
    gl::RendererOptions renderer_options;
    renderer_options.ffd_path = options.ffd_path;
    Result<gl::Renderer> renderer =
        gl::Renderer::create(context->get_proc_address(), renderer_options);
    if (!renderer) return fail(renderer.status().message());
    // Destroyed before the renderer and the context (GL objects need their context).
    Result<demo::Stage> stage = demo::Stage::create(*renderer);
    if (!stage) return fail(stage.status().message());
    turntable::Gpu gpu{*context, *renderer, *stage, options.ffd_path};

    std::vector<std::string> failed;
    std::size_t differing = 0;
    for (std::size_t j = 0; j < jobs.size(); ++j) {
        const Job& job = jobs[j];
        const std::string name = job.model ? job.model->string() : "the default asset";
        if (batch)
            std::printf("model %zu/%zu: %s -> %s\n", j + 1, jobs.size(), name.c_str(),
                        job.out.c_str());
        turntable::RenderOptions render = options.render;
        render.compare = job.compare;
        const turntable::ModelOutcome outcome =
            turntable::render_model(job.model, job.out, render, gpu);
        if (outcome.failed) {
            std::fprintf(stderr, "latticeskin-turntable: %s%s\n",
                         batch ? (name + ": failed: ").c_str() : "", outcome.error.c_str());
            failed.push_back(name + " (" + outcome.error + ")");
        } else if (outcome.past_tolerance > 0) {
            std::fprintf(stderr,
                         "latticeskin-turntable: %s: %llu frames differ from %s by more than "
                         "--max-changed-pixels\n",
                         name.c_str(), static_cast<unsigned long long>(outcome.past_tolerance),
                         job.compare->c_str());
            ++differing;
        }
    }
    if (batch) {
        std::printf("batch: %zu models, %zu rendered, %zu failed\n", jobs.size(),
                    jobs.size() - failed.size(), failed.size());
        for (const std::string& f : failed)
            std::fprintf(stderr, "latticeskin-turntable: failed: %s\n", f.c_str());
    }
    return failed.empty() && differing == 0 ? cli::exit_success : cli::exit_failure;
}

}  // namespace

int main(int argc, char** argv) {
    cli::line_buffer_stdout();
    return cli::finish("latticeskin-turntable", run(argc, argv));
}
