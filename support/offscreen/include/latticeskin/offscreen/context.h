// Offscreen OpenGL 3.3 core contexts for the programs and tests, without a display: OSMesa
// (llvmpipe) or EGL without a display (a GPU vendor's EGL device, or Mesa's surfaceless
// platform). Both render into a framebuffer object of the requested size; both libraries are
// linked, which is safe here: a test creates and uses both kinds in one process.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "latticeskin/common/status.h"
#include "latticeskin/demo/image.h"
#include "latticeskin/gl/functions.h"

namespace latticeskin::offscreen {

enum class Backend : std::uint8_t {
    automatic,  // EGL when it gives a 3.3 core context, else OSMesa
    osmesa,
    egl,
};
const char* to_string(Backend backend);
std::optional<Backend> parse_backend(std::string_view name);  // "osmesa", "egl", "auto"

// Samples per pixel of the framebuffer unless asked otherwise: 4x MSAA, so edges do not
// shimmer between a turntable's frames.
inline constexpr int kDefaultSamples = 4;

class Context {
public:
    // A 3.3 core context made current on this thread, with its width x height RGBA8 + depth24
    // framebuffer bound and the viewport set to it. `samples` > 1: the framebuffer is
    // multisampled with min(samples, GL_MAX_SAMPLES) samples (samples() says how many) and
    // resolved into a single-sampled one by read_pixels(); 0 or 1: single-sampled. Errors name
    // the backend and what failed (also a negative `samples`).
    static Result<Context> create(Backend backend, int width, int height,
                                  int samples = kDefaultSamples);

    Context(Context&&) noexcept;
    Context& operator=(Context&&) noexcept;
    ~Context();  // destroys the framebuffer and the context (makes it current first)

    Backend backend() const;                 // osmesa or egl, never automatic
    const std::string& description() const;  // "EGL surfaceless: 4.5 (Core Profile) Mesa ..."
    gl::GetProcAddress get_proc_address() const;
    const gl::GlFunctions& gl() const;
    int width() const;
    int height() const;
    int samples() const;  // 1 when single-sampled

    Status make_current();
    void bind_framebuffer();  // the context's framebuffer (the one drawn into) and viewport
    // The framebuffer's colour, top row first (resolved first when multisampled); leaves the
    // framebuffer bound.
    demo::Image read_pixels();

    struct Impl;

private:
    explicit Context(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace latticeskin::offscreen
