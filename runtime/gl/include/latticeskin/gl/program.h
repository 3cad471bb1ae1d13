// Compiling and linking GLSL programs with clear errors. The renderer builds its own programs
// from the embedded shaders; an engine may build its own with the same function.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "latticeskin/common/status.h"
#include "latticeskin/gl/functions.h"

namespace latticeskin::gl {

// One piece of a shader's source; `name` identifies it in error messages (GL reports errors
// as "<piece index>:<line>", and the message lists which piece each index is).
struct ShaderSource {
    std::string_view name;
    std::string_view text;
};

struct ProgramSources {
    std::span<const ShaderSource> vertex;
    std::span<const ShaderSource> fragment;          // empty: vertex stage only
    std::span<const char* const> feedback_varyings;  // captured interleaved, in this order
    std::span<const ShaderSource> compute;           // a compute program: nothing else (GL 4.3)
};

// A linked program; deletes it on destruction (with the context that built it current).
class ShaderProgram {
public:
    // Errors (invalid_data) name the program and the stage and carry the GL info log, e.g.
    // "GL: program 'ffd uniform': vertex shader does not compile: 0:12(3): error: ... (pieces:
    // 0 = header, 1 = lattice.glsl, ...)".
    static Result<ShaderProgram> build(const GlFunctions& gl, std::string_view label,
                                       const ProgramSources& sources);

    ShaderProgram(ShaderProgram&& other) noexcept;
    ShaderProgram& operator=(ShaderProgram&& other) noexcept;
    ShaderProgram(const ShaderProgram&) = delete;
    ShaderProgram& operator=(const ShaderProgram&) = delete;
    ~ShaderProgram();

    GLuint id() const { return id_; }
    GLint uniform(const char* name) const;  // -1 when the program has no such active uniform

private:
    ShaderProgram(const GlFunctions* gl, GLuint id) : gl_(gl), id_(id) {}

    const GlFunctions* gl_ = nullptr;
    GLuint id_ = 0;
};

}  // namespace latticeskin::gl
