// latticeskin-viewer: a GLFW window on a scene (the same scenes and stage as the turntable).
// Mouse: drag to orbit, wheel to zoom, right-drag a point of the surface to move it (DMFFD,
// direct_manipulation.h). Keys: space play/pause, left/right step one frame (pauses), tab next
// animation, C cage, W wireframe, S screenshot, Backspace drop the surface edits, Esc quit; on a
// character (animation_controls.h): N cross-fade to the next clip, A additive layer on/off, L
// look-at following the mouse; H hides the overlay (overlay.h: clips, times, weights, frame
// rate, triangles, the keys).
// --frames N --screenshot FILE renders N frames (1/30 s apart), writes the last and exits: for
// CI under xvfb-run; --drag scripts a right-drag in them, --press KEYS presses keys on the
// first frame (e.g. NAL). A character refines in the screen-space mode with the viewer's own
// camera (--refine, --refine-pixels); the overlay shows the refinement's share of the frame,
// and a scripted run prints it.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include <latticeskin/cli/cli.h>
#include <latticeskin/demo/character_scene.h>
#include <latticeskin/demo/image.h>
#include <latticeskin/demo/scene.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gl/functions.h>
#include <latticeskin/gl/renderer.h>

#include "animation_controls.h"
#include "direct_manipulation.h"
#include "overlay.h"

// After glcorearb.h (functions.h): GLFW includes no GL header of its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

using namespace latticeskin;

namespace {

constexpr const char* kUsage =
    "usage: latticeskin-viewer [MODEL.gltf|.glb|.bake] [--anim NAME|INDEX]\n"
    "                          [--controller rbf-bend|jiggle|fem] [--size WxH (960x720)]\n"
    "                          [--ffd-path uniform|texture|buffer]\n"
    "                          [--frames N --screenshot FILE [--drag X0,Y0,X1,Y1]]\n"
    "                          [--press KEYS] [--refine off|pixels|fraction (pixels)]\n"
    "                          [--refine-pixels P (1)]\n"
    "Mouse: drag to orbit, wheel to zoom, right-drag the surface to move it. Keys: space\n"
    "play/pause, left/right step, tab next animation, N cross-fade to the next clip, A additive\n"
    "layer on/off, L look-at following the mouse, C cage, W wireframe, S screenshot, H overlay\n"
    "on/off, Backspace drop the surface edits, Esc quit. --press KEYS presses those keys\n"
    "(letters) on the first frame.\n"
    "--refine: how a character refines: pixels (a threshold of --refine-pixels P pixels on\n"
    "screen, from the viewer's camera each frame), fraction (the asset's threshold as a fraction\n"
    "of its size) or off. The overlay shows the refinement's time and share of the frame; a\n"
    "scripted run prints them.\n" LATTICESKIN_CLI_EXIT_STATUS_HELP;

constexpr double kStep = 1.0 / 30.0;  // seconds per stepped (or scripted) frame

struct Options {
    demo::SceneOptions scene;
    int width = 960;
    int height = 720;
    std::optional<gl::FfdPath> ffd_path;
    int frames = 0;  // > 0: scripted run
    std::optional<std::filesystem::path> screenshot;
    std::optional<viewer::ScriptedDrag> drag;
    std::string press;  // keys pressed on the first frame
    character::RefinementLod::Mode refine = character::RefinementLod::Mode::pixels;
    double refine_pixels = 1.0;
};

int usage_error(const std::string& message) {
    return cli::usage_error("latticeskin-viewer", message, kUsage);
}

int fail(const std::string& message) {
    std::fprintf(stderr, "latticeskin-viewer: %s\n", message.c_str());
    return cli::exit_failure;
}

void print_warning(void*, LogLevel level, std::string_view message) {
    std::fprintf(stderr, "latticeskin-viewer: %s: %.*s\n", to_string(level),
                 static_cast<int>(message.size()), message.data());
}

std::string glfw_error() {
    const char* description = nullptr;
    glfwGetError(&description);
    return description != nullptr ? description : "no description";
}

std::optional<int> parse(int argc, char** argv, Options& options) {
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (cli::is_help(arg)) {
            std::printf("%s", kUsage);
            return 0;
        }
        if (arg == "--anim" || arg == "--controller" || arg == "--size" || arg == "--frames" ||
            arg == "--screenshot" || arg == "--ffd-path" || arg == "--drag" || arg == "--press" ||
            arg == "--refine" || arg == "--refine-pixels") {
            if (i + 1 == argc) return usage_error(arg + " needs a value");
            const std::string v = argv[++i];
            if (arg == "--anim") {
                options.scene.animation = v;
            } else if (arg == "--controller") {
                const std::optional<demo::SceneController> controller = demo::parse_controller(v);
                if (!controller)
                    return usage_error("--controller: '" + v + "' is not rbf-bend, jiggle or fem");
                options.scene.controller = *controller;
            } else if (arg == "--size") {
                int w = 0, h = 0;
                char tail = 0;
                if (std::sscanf(v.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 ||
                    w > 8192 || h > 8192) {
                    return usage_error("--size: '" + v + "' is not WxH with 16..8192 each");
                }
                options.width = w;
                options.height = h;
            } else if (arg == "--frames") {
                char* end = nullptr;
                const long frames = std::strtol(v.c_str(), &end, 10);
                if (*end != '\0' || frames < 1 || frames > 100000)
                    return usage_error("--frames: '" + v + "' is not 1..100000");
                options.frames = static_cast<int>(frames);
            } else if (arg == "--screenshot") {
                options.screenshot = v;
            } else if (arg == "--drag") {
                options.drag = viewer::parse_drag(v);
                if (!options.drag)
                    return usage_error("--drag: '" + v + "' is not X0,Y0,X1,Y1 with 0..1 each");
            } else if (arg == "--refine") {
                const std::optional<character::RefinementLod::Mode> mode =
                    demo::parse_refinement_mode(v);
                if (!mode)
                    return usage_error("--refine: '" + v + "' is not off, pixels or fraction");
                options.refine = *mode;
            } else if (arg == "--refine-pixels") {
                char* end = nullptr;
                const double pixels = std::strtod(v.c_str(), &end);
                if (v.empty() || *end != '\0' || !(pixels > 0.0 && pixels <= 1e6))
                    return usage_error("--refine-pixels: '" + v + "' is not above 0 (pixels)");
                options.refine_pixels = pixels;
            } else if (arg == "--press") {
                for (const char c : v) {
                    if (!std::isalpha(static_cast<unsigned char>(c)))
                        return usage_error("--press: '" + v + "' is not letters");
                }
                options.press = v;
            } else {
                options.ffd_path = gl::parse_ffd_path(v);
                if (!options.ffd_path)
                    return usage_error("--ffd-path: '" + v + "' is not uniform, texture or buffer");
            }
        } else if (!arg.empty() && arg[0] != '-' && !options.scene.model) {
            options.scene.model = arg;
        } else {
            return usage_error("unknown argument '" + arg + "'");
        }
    }
    if ((options.frames > 0) != options.screenshot.has_value())
        return usage_error("--frames and --screenshot go together");
    if (options.drag && options.frames == 0) return usage_error("--drag needs --frames");
    return std::nullopt;
}

// Everything the window's callbacks change, reached through the window's user pointer.
struct ViewerState {
    demo::Scene* scene = nullptr;
    demo::Orbit orbit;
    demo::SceneDraw draw;
    bool playing = true;
    double time = 0.0;
    double step = 0.0;  // a pending manual step (seconds)
    bool screenshot = false;
    bool animation_changed = false;
    bool dragging = false;
    double last_x = 0.0, last_y = 0.0;
    viewer::DirectManipulation* manipulation = nullptr;  // null: the scene has no character
    gl::Camera camera;                                   // of the frame on screen
    viewer::AnimationControls* controls = nullptr;       // on a character scene
    bool overlay = true;
    std::optional<glm::dvec2> cursor;           // window coordinates, once the mouse moved
    demo::CharacterScene* character = nullptr;  // the scene, when it is a character
    double refinement_ms = 0.0;                 // per frame, smoothed as the frame rate is
};

void report(const Status& status) {
    if (!status) std::fprintf(stderr, "latticeskin-viewer: %s\n", status.message().c_str());
}

ViewerState& state_of(GLFWwindow* window) {
    return *static_cast<ViewerState*>(glfwGetWindowUserPointer(window));
}

void on_key(GLFWwindow* window, int key, int, int action, int) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    ViewerState& s = state_of(window);
    switch (key) {
        case GLFW_KEY_SPACE: s.playing = !s.playing; break;
        case GLFW_KEY_RIGHT:
            s.playing = false;
            s.step += kStep;
            break;
        case GLFW_KEY_LEFT:
            s.playing = false;
            s.step -= kStep;
            break;
        case GLFW_KEY_TAB: s.animation_changed = true; break;
        case GLFW_KEY_C: s.draw.cage = !s.draw.cage; break;
        case GLFW_KEY_W: s.draw.wireframe = !s.draw.wireframe; break;
        case GLFW_KEY_S: s.screenshot = true; break;
        case GLFW_KEY_BACKSPACE:
            if (s.manipulation != nullptr) s.manipulation->clear();
            break;
        case GLFW_KEY_H: s.overlay = !s.overlay; break;
        case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(window, GLFW_TRUE); break;
        default:
            if (s.controls != nullptr) s.controls->on_key(key);
            break;
    }
}

void on_button(GLFWwindow* window, int button, int action, int) {
    ViewerState& s = state_of(window);
    if (s.manipulation != nullptr)
        report(s.manipulation->on_button(window, button, action, s.camera));
    if (button != GLFW_MOUSE_BUTTON_LEFT) return;
    s.dragging = action == GLFW_PRESS;
    glfwGetCursorPos(window, &s.last_x, &s.last_y);
}

void on_cursor(GLFWwindow* window, double x, double y) {
    ViewerState& s = state_of(window);
    s.cursor = glm::dvec2(x, y);
    if (s.manipulation != nullptr) report(s.manipulation->on_cursor(window, s.camera));
    if (!s.dragging) return;
    s.orbit.yaw -= 0.01f * static_cast<float>(x - s.last_x);
    s.orbit.pitch =
        std::clamp(s.orbit.pitch + 0.01f * static_cast<float>(y - s.last_y), -1.4f, 1.4f);
    s.last_x = x;
    s.last_y = y;
}

void on_scroll(GLFWwindow* window, double, double dy) {
    ViewerState& s = state_of(window);
    s.orbit.zoom = std::clamp(s.orbit.zoom * std::pow(0.9f, static_cast<float>(dy)), 0.05f, 20.0f);
}

// The window's GL context, current on this thread, and glfwTerminate at the end.
struct Glfw {
    GLFWwindow* window = nullptr;
    ~Glfw() {
        if (window != nullptr) glfwDestroyWindow(window);
        glfwTerminate();
    }
};

Status save(const gl::GlFunctions& gl, GLFWwindow* window, const std::filesystem::path& path) {
    int width = 0, height = 0;
    glfwGetFramebufferSize(window, &width, &height);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    return demo::write_png(path, demo::read_pixels(gl, width, height));
}

std::string title(const demo::Scene& scene, const ViewerState& s) {
    const std::string playing =
        s.controls != nullptr ? s.controls->playing() : scene.animation_name(scene.animation());
    return "latticeskin-viewer: " + playing + (s.playing ? "" : " (paused)");
}

// What the overlay shows: frame rate, the scene's triangles and the animation at the top, the
// keys at the bottom.
std::vector<viewer::Overlay::Line> overlay_lines(const demo::Scene& scene, const ViewerState& s,
                                                 double fps) {
    const glm::vec4 dim(0.6f, 0.65f, 0.7f, 1.0f);
    std::vector<viewer::Overlay::Line> lines;
    const std::string description = scene.description();
    lines.push_back({format("%s  %5.1f fps (%5.1f ms)  %s",
                            description.substr(0, description.find(':')).c_str(), fps,
                            fps > 0.0 ? 1000.0 / fps : 0.0, s.playing ? "playing" : "paused")});
    const demo::SceneStats stats = scene.stats();
    lines.push_back(
        {format("triangles %u: lattice %u, blend %u, direct %u, rigid %u; vertices %u; %u draws",
                stats.triangles(), stats.lattice_triangles, stats.blend_triangles,
                stats.direct_triangles, stats.rigid_triangles, stats.vertices, stats.draw_calls),
         dim});
    const double frame_ms = fps > 0.0 ? 1000.0 / fps : 0.0;
    lines.push_back(
        {format("refinement %s: %.3f ms, %.1f%% of the frame",
                s.character != nullptr ? demo::to_string(s.character->refinement_mode())
                                       : "(Table 1's settings)",
                s.refinement_ms, frame_ms > 0.0 ? 100.0 * s.refinement_ms / frame_ms : 0.0),
         dim});
    if (s.controls != nullptr) s.controls->describe(lines);
    return lines;
}

const std::vector<viewer::Overlay::Line>& key_lines() {
    const glm::vec4 dim(0.6f, 0.65f, 0.7f, 1.0f);
    static const std::vector<viewer::Overlay::Line> lines = {
        {"space play  left/right step  tab next clip  n cross-fade  a additive", dim},
        {"l look-at (mouse)  c cage  w wireframe  s screenshot  h overlay  esc quit", dim}};
    return lines;
}

int key_of(char c) {
    return GLFW_KEY_A + (std::toupper(static_cast<unsigned char>(c)) - 'A');
}

}  // namespace

int main(int argc, char** argv) {
    Options options;
    if (const std::optional<int> code = parse(argc, argv, options)) return *code;
    options.scene.log = LogSink{print_warning, nullptr};

    if (glfwInit() != GLFW_TRUE)
        return fail("GLFW: cannot initialise (no display?): " + glfw_error());
    Glfw glfw;
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfw.window =
        glfwCreateWindow(options.width, options.height, "latticeskin-viewer", nullptr, nullptr);
    if (glfw.window == nullptr)
        return fail("GLFW: no window with a GL 3.3 core context: " + glfw_error());
    glfwMakeContextCurrent(glfw.window);
    glfwSwapInterval(options.frames > 0 ? 0 : 1);

    gl::RendererOptions renderer_options;
    renderer_options.ffd_path = options.ffd_path;
    Result<gl::Renderer> renderer = gl::Renderer::create(
        reinterpret_cast<gl::GetProcAddress>(glfwGetProcAddress), renderer_options);
    if (!renderer) return fail(renderer.status().message());
    Result<demo::Stage> stage = demo::Stage::create(*renderer);
    if (!stage) return fail(stage.status().message());
    Result<std::unique_ptr<demo::Scene>> created = demo::create_scene(*renderer, options.scene);
    if (!created) return fail(created.status().message());
    demo::Scene& scene = **created;
    // Before the framing's updates, so that a character starts at its level of detail.
    auto* character = dynamic_cast<demo::CharacterScene*>(&scene);
    if (character) {
        const Status refine = character->set_refinement(options.refine, options.refine_pixels);
        if (!refine) return fail(refine.message());
    }
    Result<lattice::AabbF> framing = demo::animation_bounds(scene, 24);
    if (!framing) return fail(framing.status().message());
    std::printf("scene: %s\nGL: %s; FFD path: %s\n", scene.description().c_str(),
                renderer->gl_description().c_str(), gl::to_string(renderer->ffd_path()));

    // Only a character can be dragged; without --drag other scenes just go without.
    Result<std::unique_ptr<viewer::DirectManipulation>> manipulation =
        viewer::DirectManipulation::attach(scene);
    if (!manipulation && options.drag) return fail(manipulation.status().message());
    Result<viewer::Overlay> overlay = viewer::Overlay::create(renderer->gl());
    if (!overlay) return fail(overlay.status().message());
    std::unique_ptr<viewer::AnimationControls> controls;
    if (character) controls = std::make_unique<viewer::AnimationControls>(*character);

    ViewerState s;
    s.scene = &scene;
    s.character = character;
    if (manipulation) s.manipulation = manipulation->get();
    s.controls = controls.get();
    glfwSetWindowUserPointer(glfw.window, &s);
    glfwSetKeyCallback(glfw.window, on_key);
    glfwSetMouseButtonCallback(glfw.window, on_button);
    glfwSetCursorPosCallback(glfw.window, on_cursor);
    glfwSetScrollCallback(glfw.window, on_scroll);
    glfwSetWindowTitle(glfw.window, title(scene, s).c_str());

    const gl::GlFunctions& gl = renderer->gl();
    double last = glfwGetTime();
    double fps = 0.0;
    int screenshots = 0;
    const double started = last;
    double refinement_seconds = 0.0;  // over every frame, for a scripted run's report
    for (int frame = 0; !glfwWindowShouldClose(glfw.window); ++frame) {
        glfwPollEvents();
        if (frame == 0) {
            for (const char c : options.press)
                on_key(glfw.window, key_of(c), 0, GLFW_PRESS, 0);
        }
        const double now = glfwGetTime();
        double dt = options.frames > 0 ? kStep : std::min(now - last, 0.1);
        // From the second frame: before the first there is no frame to time.
        if (frame > 0 && now > last)
            fps = fps == 0.0 ? 1.0 / (now - last) : 0.9 * fps + 0.1 / (now - last);
        last = now;
        if (s.animation_changed) {
            s.animation_changed = false;
            const std::uint32_t next = (scene.animation() + 1) % scene.animation_count();
            Status selected = scene.select_animation(next);
            if (selected) framing = demo::animation_bounds(scene, 24);
            if (!selected) return fail(selected.message());
            if (!framing) return fail(framing.status().message());
            s.time = 0.0;
            dt = 0.0;
            if (controls) controls->restart();
            glfwSetWindowTitle(glfw.window, title(scene, s).c_str());
        }
        if (!s.playing) dt = 0.0;
        int width = 0, height = 0;
        glfwGetFramebufferSize(glfw.window, &width, &height);
        const float aspect = height > 0 ? static_cast<float>(width) / height : 1.0f;
        s.camera = demo::orbit_camera(*framing, s.orbit, aspect);
        if (options.drag) {
            const Status scripted =
                s.manipulation->script(*options.drag, frame, options.frames, glfw.window, s.camera);
            if (!scripted) return fail(scripted.message());
        }
        s.time = std::max(0.0, s.time + dt + s.step);
        // A step backwards gives controllers no time (a mass-spring does not run backwards); a
        // character plays on its animator's clock, so that fades and events play out. Its
        // pixels mode refines for the camera of this frame.
        if (character) {
            const Status viewed =
                character->set_view(s.camera, glm::vec2(float(width), float(height)));
            if (!viewed) return fail(viewed.message());
        }
        Status status;
        if (controls) {
            int window_width = 0, window_height = 0;
            glfwGetWindowSize(glfw.window, &window_width, &window_height);
            glm::vec2 cursor(0.0f);  // the middle of the view until the mouse moves
            if (s.cursor && window_width > 0 && window_height > 0) {
                cursor = glm::vec2(float(2.0 * s.cursor->x / window_width - 1.0),
                                   float(1.0 - 2.0 * s.cursor->y / window_height));
            }
            controls->aim_at(s.camera, cursor);
            status = controls->advance(dt + s.step);
        } else {
            status = scene.update(s.time, std::max(0.0, dt + s.step));
        }
        s.step = 0.0;
        const double refined_ms = scene.stats().refinement_seconds * 1e3;
        refinement_seconds += refined_ms * 1e-3;
        s.refinement_ms = frame == 0 ? refined_ms : 0.9 * s.refinement_ms + 0.1 * refined_ms;
        gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
        gl.Viewport(0, 0, width, height);
        if (status) status = stage->draw(*renderer, scene, *framing, s.orbit, aspect, s.draw);
        if (status && s.overlay) {
            status = overlay->draw(overlay_lines(scene, s, fps), viewer::Overlay::Corner::top_left,
                                   width, height);
            if (status) {
                status =
                    overlay->draw(key_lines(), viewer::Overlay::Corner::bottom_left, width, height);
            }
        }
        if (!status) return fail(status.message());
        if (options.frames > 0 && frame + 1 == options.frames) {
            gl.Finish();
            status = save(gl, glfw.window, *options.screenshot);
            if (!status) return fail(status.message());
            std::printf("screenshot: %s (%dx%d, after %d frames)\n", options.screenshot->c_str(),
                        width, height, options.frames);
            if (options.drag) std::printf("%s\n", s.manipulation->report().c_str());
            const double wall = glfwGetTime() - started;
            std::printf("refinement %s: %.3f ms per frame, %.1f%% of the frame time (%d frames)\n",
                        character != nullptr ? demo::to_string(character->refinement_mode())
                                             : "(Table 1's settings)",
                        refinement_seconds * 1e3 / options.frames,
                        wall > 0.0 ? 100.0 * refinement_seconds / wall : 0.0, options.frames);
            break;
        }
        if (s.screenshot) {
            s.screenshot = false;
            char name[48];
            std::snprintf(name, sizeof name, "latticeskin-screenshot-%04d.png", screenshots++);
            status = save(gl, glfw.window, name);
            std::printf("%s\n", status ? name : status.message().c_str());
        }
        glfwSwapBuffers(glfw.window);
        glfwSetWindowTitle(glfw.window, title(scene, s).c_str());
    }
    return 0;
}
