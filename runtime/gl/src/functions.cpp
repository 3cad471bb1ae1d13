#include "latticeskin/gl/functions.h"

#include <cstdio>
#include <cstring>

namespace latticeskin::gl {

namespace {

Status unavailable(std::string message) {
    return Status(StatusCode::unavailable, std::move(message));
}

template <class F>
F load(GetProcAddress get_proc_address, const char* name) {
    return reinterpret_cast<F>(get_proc_address(name));
}

// "4.5 (Core Profile) Mesa 22.3.6" -> 4, 5; "OpenGL ES 3.2 Mesa" -> ES.
bool parse_version(const char* text, GlVersion& version) {
    if (std::strncmp(text, "OpenGL ES", 9) == 0) return false;
    return std::sscanf(text, "%d.%d", &version.major, &version.minor) == 2;
}

}  // namespace

Result<GlFunctions> load_gl_functions(GetProcAddress get_proc_address, GlVersion* version_out) {
    if (get_proc_address == nullptr)
        return invalid_argument("GL: no GetProcAddress function given");
    const auto get_string = load<PFNGLGETSTRINGPROC>(get_proc_address, "glGetString");
    if (get_string == nullptr) return unavailable("GL: GetProcAddress found no glGetString");
    const auto* version_text = reinterpret_cast<const char*>(get_string(GL_VERSION));
    if (version_text == nullptr) {
        return unavailable("GL: glGetString(GL_VERSION) returned nothing: no context is current");
    }
    GlVersion version;
    const auto* renderer = reinterpret_cast<const char*>(get_string(GL_RENDERER));
    version.description = format_text("%s, %s", version_text, renderer != nullptr ? renderer : "?");
    const bool desktop = parse_version(version_text, version);
    version.core_profile = desktop && std::strstr(version_text, "Core Profile") != nullptr;
    if (!desktop || version.major < 3 || (version.major == 3 && version.minor < 3)) {
        return unavailable(format(
            "GL: OpenGL 3.3 or newer is required, the current context is %s; create a 3.3 core "
            "profile context (OSMesaCreateContextAttribs with OSMESA_CORE_PROFILE, EGL with "
            "EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, GLFW with GLFW_OPENGL_CORE_PROFILE)",
            version.description.c_str()));
    }

    GlFunctions gl;
    const char* missing = nullptr;
#define LATTICESKIN_GL_LOAD(type, name)                 \
    gl.name = load<type>(get_proc_address, "gl" #name); \
    if (gl.name == nullptr && missing == nullptr) missing = "gl" #name;
    LATTICESKIN_GL_FUNCTIONS(LATTICESKIN_GL_LOAD)
#undef LATTICESKIN_GL_LOAD
    if (missing != nullptr) {
        return unavailable(
            format("GL: %s is missing from %s", missing, version.description.c_str()));
    }
    if (version.major > 4 || (version.major == 4 && version.minor >= 3)) {
        gl.compute = true;
#define LATTICESKIN_GL43_LOAD(type, name)               \
    gl.name = load<type>(get_proc_address, "gl" #name); \
    gl.compute = gl.compute && gl.name != nullptr;
        LATTICESKIN_GL43_FUNCTIONS(LATTICESKIN_GL43_LOAD)
#undef LATTICESKIN_GL43_LOAD
    }
    if (version_out != nullptr) *version_out = std::move(version);
    return gl;
}

const char* gl_error_name(GLenum error) {
    switch (error) {
        case GL_NO_ERROR: return "GL_NO_ERROR";
        case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
        case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
        case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
        case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
        case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
        default: return "unknown GL error";
    }
}

}  // namespace latticeskin::gl
