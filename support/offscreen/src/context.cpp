#include "latticeskin/offscreen/context.h"
#include "latticeskin/common/memory.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cstring>
#include <utility>

namespace latticeskin::offscreen {

namespace {

Status unavailable(std::string message) {
    return Status(StatusCode::unavailable, std::move(message));
}

gl::GlProc osmesa_proc(const char* name) {
    return reinterpret_cast<gl::GlProc>(OSMesaGetProcAddress(name));
}
gl::GlProc egl_proc(const char* name) {
    return reinterpret_cast<gl::GlProc>(eglGetProcAddress(name));
}

bool has_extension(const char* list, const char* name) {
    if (list == nullptr) return false;
    const std::size_t length = std::strlen(name);
    for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + length, name)) {
        if ((p == list || p[-1] == ' ') && (p[length] == ' ' || p[length] == '\0')) return true;
    }
    return false;
}

}  // namespace

struct Context::Impl {
    Backend backend = Backend::osmesa;
    std::string description;
    gl::GlFunctions gl;
    int width = 0;
    int height = 0;
    int samples = 1;
    GLuint framebuffer = 0;  // drawn into
    GLuint renderbuffers[2] = {};
    GLuint resolved = 0;  // multisampled only: what read_pixels resolves into
    GLuint resolved_colour = 0;
    // OSMesa
    OSMesaContext osmesa = nullptr;
    std::uint32_t osmesa_pixel = 0;  // OSMesa needs a buffer to be current; we draw to the FBO
    // EGL. The display is never terminated: eglTerminate would end every other context on the
    // same display in this process (EGL displays are per process).
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext egl = EGL_NO_CONTEXT;
    EGLSurface surface = EGL_NO_SURFACE;  // a 1x1 pbuffer where surfaceless contexts are missing

    Status make_current() {
        if (backend == Backend::osmesa) {
            if (OSMesaMakeCurrent(osmesa, &osmesa_pixel, GL_UNSIGNED_BYTE, 1, 1) == 0) {
                return unavailable("OSMesa: OSMesaMakeCurrent failed");
            }
        } else if (eglMakeCurrent(display, surface, surface, egl) == EGL_FALSE) {
            return unavailable(format("EGL: eglMakeCurrent failed (0x%x)", eglGetError()));
        }
        return {};
    }

    ~Impl() {
        if (osmesa == nullptr && egl == EGL_NO_CONTEXT) return;
        if (make_current().ok() && framebuffer != 0) {
            gl.DeleteFramebuffers(1, &framebuffer);
            gl.DeleteRenderbuffers(2, renderbuffers);
            if (resolved != 0) {
                gl.DeleteFramebuffers(1, &resolved);
                gl.DeleteRenderbuffers(1, &resolved_colour);
            }
        }
        if (osmesa != nullptr) {
            OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
            OSMesaDestroyContext(osmesa);
        }
        if (egl != EGL_NO_CONTEXT) {
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            if (surface != EGL_NO_SURFACE) eglDestroySurface(display, surface);
            eglDestroyContext(display, egl);
        }
    }
};

namespace {

Status create_osmesa(Context::Impl& c) {
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    c.osmesa = OSMesaCreateContextAttribs(attributes, nullptr);
    if (c.osmesa == nullptr)
        return unavailable("OSMesa: no 3.3 core context (OSMesaCreateContextAttribs failed)");
    c.backend = Backend::osmesa;
    return c.make_current();
}

// EGL devices first (a GPU vendor's), hardware before Mesa's software device, then Mesa's
// surfaceless platform.
EGLDisplay egl_display(std::string& platform) {
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display == nullptr) return EGL_NO_DISPLAY;
    const auto query_devices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    const auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    Vector<EGLDeviceEXT> devices(16);
    EGLint device_count = 0;
    if (has_extension(client, "EGL_EXT_platform_device") && query_devices != nullptr &&
        query_device_string != nullptr &&
        query_devices(static_cast<EGLint>(devices.size()), devices.data(), &device_count) ==
            EGL_TRUE) {
        for (EGLint i = 0; i < device_count; ++i) {
            if (has_extension(query_device_string(devices[i], EGL_EXTENSIONS),
                              "EGL_MESA_device_software"))
                continue;
            EGLDisplay display = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
            if (display != EGL_NO_DISPLAY && eglInitialize(display, nullptr, nullptr) == EGL_TRUE) {
                platform = format("EGL device %d", i);
                return display;
            }
        }
    }
    if (has_extension(client, "EGL_MESA_platform_surfaceless")) {
        EGLDisplay display =
            get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        if (display != EGL_NO_DISPLAY && eglInitialize(display, nullptr, nullptr) == EGL_TRUE) {
            platform = "EGL surfaceless";
            return display;
        }
    }
    return EGL_NO_DISPLAY;
}

Status create_egl(Context::Impl& c) {
    std::string platform;
    c.display = egl_display(platform);
    if (c.display == EGL_NO_DISPLAY) {
        return unavailable(
            "EGL: no display without a window system (no EGL device and no "
            "EGL_MESA_platform_surfaceless)");
    }
    if (eglBindAPI(EGL_OPENGL_API) == EGL_FALSE)
        return unavailable("EGL: eglBindAPI(EGL_OPENGL_API) failed");
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                        EGL_PBUFFER_BIT,
                                        EGL_RENDERABLE_TYPE,
                                        EGL_OPENGL_BIT,
                                        EGL_RED_SIZE,
                                        8,
                                        EGL_GREEN_SIZE,
                                        8,
                                        EGL_BLUE_SIZE,
                                        8,
                                        EGL_ALPHA_SIZE,
                                        8,
                                        EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (eglChooseConfig(c.display, config_attributes, &config, 1, &configs) == EGL_FALSE ||
        configs == 0) {
        return unavailable(format("%s: no OpenGL pbuffer config", platform.c_str()));
    }
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         3,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         3,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    c.egl = eglCreateContext(c.display, config, EGL_NO_CONTEXT, context_attributes);
    if (c.egl == EGL_NO_CONTEXT) {
        return unavailable(
            format("%s: no 3.3 core context (0x%x)", platform.c_str(), eglGetError()));
    }
    if (!has_extension(eglQueryString(c.display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context")) {
        const EGLint pbuffer[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
        c.surface = eglCreatePbufferSurface(c.display, config, pbuffer);
        if (c.surface == EGL_NO_SURFACE)
            return unavailable(format("%s: no pbuffer", platform.c_str()));
    }
    c.backend = Backend::egl;
    c.description = platform;
    return c.make_current();
}

Status create_framebuffer(Context::Impl& c, int samples) {
    const gl::GlFunctions& gl = c.gl;
    GLint max_samples = 1;
    gl.GetIntegerv(GL_MAX_SAMPLES, &max_samples);
    c.samples = std::max(1, std::min(samples, static_cast<int>(max_samples)));
    const auto storage = [&](GLenum format) {
        if (c.samples > 1) {
            gl.RenderbufferStorageMultisample(GL_RENDERBUFFER, c.samples, format, c.width,
                                              c.height);
        } else {
            gl.RenderbufferStorage(GL_RENDERBUFFER, format, c.width, c.height);
        }
    };
    const auto complete = [&](const char* what) -> Status {
        const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
        if (status == GL_FRAMEBUFFER_COMPLETE) return {};
        return unavailable(format("%s: a %dx%d %s framebuffer (%d samples) is incomplete (0x%x)",
                                  to_string(c.backend), c.width, c.height, what, c.samples,
                                  status));
    };
    if (c.samples > 1) {
        gl.GenFramebuffers(1, &c.resolved);
        gl.GenRenderbuffers(1, &c.resolved_colour);
        gl.BindFramebuffer(GL_FRAMEBUFFER, c.resolved);
        gl.BindRenderbuffer(GL_RENDERBUFFER, c.resolved_colour);
        gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, c.width, c.height);
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                   c.resolved_colour);
        LATTICESKIN_RETURN_IF_ERROR(complete("RGBA8 resolve"));
    }
    gl.GenFramebuffers(1, &c.framebuffer);
    gl.GenRenderbuffers(2, c.renderbuffers);
    gl.BindFramebuffer(GL_FRAMEBUFFER, c.framebuffer);
    gl.BindRenderbuffer(GL_RENDERBUFFER, c.renderbuffers[0]);
    storage(GL_RGBA8);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                               c.renderbuffers[0]);
    gl.BindRenderbuffer(GL_RENDERBUFFER, c.renderbuffers[1]);
    storage(GL_DEPTH_COMPONENT24);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                               c.renderbuffers[1]);
    gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
    LATTICESKIN_RETURN_IF_ERROR(complete("RGBA8 + depth"));
    gl.Viewport(0, 0, c.width, c.height);
    return {};
}

Result<std::unique_ptr<Context::Impl>> create_impl(Backend backend, int width, int height,
                                                   int samples) {
    auto c = std::make_unique<Context::Impl>();
    c->width = width;
    c->height = height;
    LATTICESKIN_RETURN_IF_ERROR(backend == Backend::osmesa ? create_osmesa(*c) : create_egl(*c));
    gl::GlVersion version;
    Result<gl::GlFunctions> functions =
        gl::load_gl_functions(backend == Backend::osmesa ? osmesa_proc : egl_proc, &version);
    if (!functions) {
        Status status = functions.status();
        return status.with_context(format("%s: ", to_string(backend)));
    }
    c->gl = *functions;
    c->description = format("%s: %s", c->description.empty() ? "OSMesa" : c->description.c_str(),
                            version.description.c_str());
    LATTICESKIN_RETURN_IF_ERROR(create_framebuffer(*c, samples));
    return c;
}

}  // namespace

const char* to_string(Backend backend) {
    switch (backend) {
        case Backend::automatic: return "auto";
        case Backend::osmesa: return "osmesa";
        case Backend::egl: return "egl";
    }
    return "?";
}

std::optional<Backend> parse_backend(std::string_view name) {
    for (const Backend backend : {Backend::automatic, Backend::osmesa, Backend::egl}) {
        if (name == to_string(backend)) return backend;
    }
    return std::nullopt;
}

Result<Context> Context::create(Backend backend, int width, int height, int samples) {
    if (width < 1 || height < 1 || width > 16384 || height > 16384) {
        return invalid_argument(format("offscreen: a %dx%d framebuffer", width, height));
    }
    if (samples < 0 || samples > 64) {
        return invalid_argument(format("offscreen: %d samples per pixel (0..64)", samples));
    }
    if (backend != Backend::automatic) {
        Result<std::unique_ptr<Impl>> impl = create_impl(backend, width, height, samples);
        if (!impl) return impl.status();
        return Context(std::move(impl).value());
    }
    Result<std::unique_ptr<Impl>> egl = create_impl(Backend::egl, width, height, samples);
    if (egl) return Context(std::move(egl).value());
    Result<std::unique_ptr<Impl>> osmesa = create_impl(Backend::osmesa, width, height, samples);
    if (osmesa) return Context(std::move(osmesa).value());
    return unavailable(format("offscreen: no backend works: %s; %s", egl.status().message().c_str(),
                              osmesa.status().message().c_str()));
}

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Context::Context(Context&&) noexcept = default;
Context& Context::operator=(Context&&) noexcept = default;
Context::~Context() = default;

Backend Context::backend() const {
    return impl_->backend;
}
const std::string& Context::description() const {
    return impl_->description;
}
gl::GetProcAddress Context::get_proc_address() const {
    return impl_->backend == Backend::osmesa ? osmesa_proc : egl_proc;
}
const gl::GlFunctions& Context::gl() const {
    return impl_->gl;
}
int Context::width() const {
    return impl_->width;
}
int Context::height() const {
    return impl_->height;
}
Status Context::make_current() {
    return impl_->make_current();
}

void Context::bind_framebuffer() {
    impl_->gl.BindFramebuffer(GL_FRAMEBUFFER, impl_->framebuffer);
    impl_->gl.Viewport(0, 0, impl_->width, impl_->height);
}

int Context::samples() const {
    return impl_->samples;
}

demo::Image Context::read_pixels() {
    const Impl& c = *impl_;
    const gl::GlFunctions& gl = c.gl;
    if (c.resolved == 0) {
        gl.BindFramebuffer(GL_FRAMEBUFFER, c.framebuffer);
        return demo::read_pixels(gl, c.width, c.height);
    }
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, c.framebuffer);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, c.resolved);
    gl.BlitFramebuffer(0, 0, c.width, c.height, 0, 0, c.width, c.height, GL_COLOR_BUFFER_BIT,
                       GL_NEAREST);
    gl.BindFramebuffer(GL_FRAMEBUFFER, c.resolved);
    demo::Image image = demo::read_pixels(gl, c.width, c.height);
    gl.BindFramebuffer(GL_FRAMEBUFFER, c.framebuffer);
    return image;
}

}  // namespace latticeskin::offscreen
