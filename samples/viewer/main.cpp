// latticeskin-viewer: a GLFW window on a scene (the same scenes and stage as the turntable).
// Mouse: drag to orbit, wheel to zoom. Keys: space play/pause, left/right step one frame
// (pauses), tab next animation, C cage, W wireframe, S screenshot, Esc quit.
// --frames N --screenshot FILE renders N frames (1/30 s apart), writes the last and exits: for
// CI under xvfb-run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#include <latticeskin/demo/image.h>
#include <latticeskin/demo/scene.h>
#include <latticeskin/demo/stage.h>
#include <latticeskin/gl/functions.h>
#include <latticeskin/gl/renderer.h>

// After glcorearb.h (functions.h): GLFW includes no GL header of its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

using namespace latticeskin;

namespace {

constexpr const char* kUsage =
    "usage: latticeskin-viewer [MODEL.gltf|.glb|.bake] [--anim NAME|INDEX]\n"
    "                          [--controller rbf-bend|jiggle] [--size WxH (960x720)]\n"
    "                          [--ffd-path uniform|texture|buffer]\n"
    "                          [--frames N --screenshot FILE]\n"
    "Mouse: drag to orbit, wheel to zoom. Keys: space play/pause, left/right step, tab next\n"
    "animation, C cage, W wireframe, S screenshot, Esc quit.\n";

constexpr double kStep = 1.0 / 30.0;  // seconds per stepped (or scripted) frame

struct Options {
    demo::SceneOptions scene;
    int width = 960;
    int height = 720;
    std::optional<gl::FfdPath> ffd_path;
    int frames = 0;  // > 0: scripted run
    std::optional<std::filesystem::path> screenshot;
};

int usage_error(const std::string& message) {
    std::fprintf(stderr, "latticeskin-viewer: %s\n%s", message.c_str(), kUsage);
    return 2;
}

int fail(const std::string& message) {
    std::fprintf(stderr, "latticeskin-viewer: %s\n", message.c_str());
    return 1;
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
        if (arg == "--help" || arg == "-h") {
            std::printf("%s", kUsage);
            return 0;
        }
        if (arg == "--anim" || arg == "--controller" || arg == "--size" || arg == "--frames" ||
            arg == "--screenshot" || arg == "--ffd-path") {
            if (i + 1 == argc) return usage_error(arg + " needs a value");
            const std::string v = argv[++i];
            if (arg == "--anim") {
                options.scene.animation = v;
            } else if (arg == "--controller") {
                const std::optional<demo::SceneController> controller = demo::parse_controller(v);
                if (!controller)
                    return usage_error("--controller: '" + v + "' is not rbf-bend or jiggle");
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
};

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
        case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(window, GLFW_TRUE); break;
        default: break;
    }
}

void on_button(GLFWwindow* window, int button, int action, int) {
    ViewerState& s = state_of(window);
    if (button != GLFW_MOUSE_BUTTON_LEFT) return;
    s.dragging = action == GLFW_PRESS;
    glfwGetCursorPos(window, &s.last_x, &s.last_y);
}

void on_cursor(GLFWwindow* window, double x, double y) {
    ViewerState& s = state_of(window);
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
    return "latticeskin-viewer: " + scene.animation_name(scene.animation()) +
           (s.playing ? "" : " (paused)");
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
    Result<lattice::AabbF> framing = demo::animation_bounds(scene, 24);
    if (!framing) return fail(framing.status().message());
    std::printf("scene: %s\nGL: %s; FFD path: %s\n", scene.description().c_str(),
                renderer->gl_description().c_str(), gl::to_string(renderer->ffd_path()));

    ViewerState s;
    s.scene = &scene;
    glfwSetWindowUserPointer(glfw.window, &s);
    glfwSetKeyCallback(glfw.window, on_key);
    glfwSetMouseButtonCallback(glfw.window, on_button);
    glfwSetCursorPosCallback(glfw.window, on_cursor);
    glfwSetScrollCallback(glfw.window, on_scroll);
    glfwSetWindowTitle(glfw.window, title(scene, s).c_str());

    const gl::GlFunctions& gl = renderer->gl();
    double last = glfwGetTime();
    int screenshots = 0;
    for (int frame = 0; !glfwWindowShouldClose(glfw.window); ++frame) {
        glfwPollEvents();
        const double now = glfwGetTime();
        double dt = options.frames > 0 ? kStep : std::min(now - last, 0.1);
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
            glfwSetWindowTitle(glfw.window, title(scene, s).c_str());
        }
        if (!s.playing) dt = 0.0;
        s.time = std::max(0.0, s.time + dt + s.step);
        // A step backwards gives controllers no time (a mass-spring does not run backwards).
        Status status = scene.update(s.time, std::max(0.0, dt + s.step));
        s.step = 0.0;
        int width = 0, height = 0;
        glfwGetFramebufferSize(glfw.window, &width, &height);
        gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
        gl.Viewport(0, 0, width, height);
        const float aspect = height > 0 ? static_cast<float>(width) / height : 1.0f;
        if (status) status = stage->draw(*renderer, scene, *framing, s.orbit, aspect, s.draw);
        if (!status) return fail(status.message());
        if (options.frames > 0 && frame + 1 == options.frames) {
            gl.Finish();
            status = save(gl, glfw.window, *options.screenshot);
            if (!status) return fail(status.message());
            std::printf("screenshot: %s (%dx%d, after %d frames)\n", options.screenshot->c_str(),
                        width, height, options.frames);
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
