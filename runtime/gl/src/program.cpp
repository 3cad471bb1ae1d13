#include "latticeskin/gl/program.h"
#include "latticeskin/common/memory.h"

#include <utility>

namespace latticeskin::gl {

namespace {

std::string piece_list(std::span<const ShaderSource> pieces) {
    std::string list = "pieces:";
    for (std::size_t i = 0; i < pieces.size(); ++i) {
        list += format(" %zu = %.*s%s", i, static_cast<int>(pieces[i].name.size()),
                       pieces[i].name.data(), i + 1 < pieces.size() ? "," : "");
    }
    return list;
}

std::string trimmed(std::string log) {
    while (!log.empty() && (log.back() == '\n' || log.back() == '\0' || log.back() == ' ')) {
        log.pop_back();
    }
    return log;
}

// Compiles one stage; on failure returns the error and deletes the shader.
Result<GLuint> compile(const GlFunctions& gl, GLenum stage, std::string_view label,
                       std::span<const ShaderSource> pieces) {
    Vector<const GLchar*> texts;
    Vector<GLint> lengths;
    for (const ShaderSource& piece : pieces) {
        texts.push_back(piece.text.data());
        lengths.push_back(static_cast<GLint>(piece.text.size()));
    }
    const GLuint shader = gl.CreateShader(stage);
    gl.ShaderSource(shader, static_cast<GLsizei>(texts.size()), texts.data(), lengths.data());
    gl.CompileShader(shader);
    GLint compiled = GL_FALSE;
    gl.GetShaderiv(shader, GL_COMPILE_STATUS, &compiled);
    if (compiled == GL_TRUE) return shader;
    GLint length = 0;
    gl.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(length > 0 ? length : 0), '\0');
    if (length > 0) gl.GetShaderInfoLog(shader, length, nullptr, log.data());
    gl.DeleteShader(shader);
    return invalid_data(format("GL: program '%.*s': %s shader does not compile: %s (%s)",
                               static_cast<int>(label.size()), label.data(),
                               stage == GL_VERTEX_SHADER     ? "vertex"
                               : stage == GL_FRAGMENT_SHADER ? "fragment"
                                                             : "compute",
                               trimmed(std::move(log)).c_str(), piece_list(pieces).c_str()));
}

}  // namespace

Result<ShaderProgram> ShaderProgram::build(const GlFunctions& gl, std::string_view label,
                                           const ProgramSources& sources) {
    const bool compute = !sources.compute.empty();
    if (compute ? !sources.vertex.empty() || !sources.fragment.empty() : sources.vertex.empty()) {
        return invalid_argument(
            format("GL: program '%.*s' needs a vertex shader or a compute shader alone",
                   static_cast<int>(label.size()), label.data()));
    }
    if (compute && !gl.compute) {
        return Status(StatusCode::unavailable,
                      format("GL: program '%.*s': compute shaders need OpenGL 4.3",
                             static_cast<int>(label.size()), label.data()));
    }
    Result<GLuint> first_stage = compute ? compile(gl, GL_COMPUTE_SHADER, label, sources.compute)
                                         : compile(gl, GL_VERTEX_SHADER, label, sources.vertex);
    if (!first_stage) return first_stage.status();
    GLuint fragment = 0;
    if (!sources.fragment.empty()) {
        Result<GLuint> compiled = compile(gl, GL_FRAGMENT_SHADER, label, sources.fragment);
        if (!compiled) {
            gl.DeleteShader(*first_stage);
            return compiled.status();
        }
        fragment = *compiled;
    }
    const GLuint program = gl.CreateProgram();
    gl.AttachShader(program, *first_stage);
    if (fragment != 0) gl.AttachShader(program, fragment);
    if (!sources.feedback_varyings.empty()) {
        gl.TransformFeedbackVaryings(program,
                                     static_cast<GLsizei>(sources.feedback_varyings.size()),
                                     sources.feedback_varyings.data(), GL_INTERLEAVED_ATTRIBS);
    }
    gl.LinkProgram(program);
    gl.DetachShader(program, *first_stage);
    gl.DeleteShader(*first_stage);
    if (fragment != 0) {
        gl.DetachShader(program, fragment);
        gl.DeleteShader(fragment);
    }
    GLint linked = GL_FALSE;
    gl.GetProgramiv(program, GL_LINK_STATUS, &linked);
    if (linked != GL_TRUE) {
        GLint length = 0;
        gl.GetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
        std::string log(static_cast<std::size_t>(length > 0 ? length : 0), '\0');
        if (length > 0) gl.GetProgramInfoLog(program, length, nullptr, log.data());
        gl.DeleteProgram(program);
        return invalid_data(format("GL: program '%.*s' does not link: %s",
                                   static_cast<int>(label.size()), label.data(),
                                   trimmed(std::move(log)).c_str()));
    }
    return ShaderProgram(&gl, program);
}

ShaderProgram::ShaderProgram(ShaderProgram&& other) noexcept
    : gl_(other.gl_), id_(std::exchange(other.id_, 0)) {}

ShaderProgram& ShaderProgram::operator=(ShaderProgram&& other) noexcept {
    if (this != &other) {
        if (id_ != 0) gl_->DeleteProgram(id_);
        gl_ = other.gl_;
        id_ = std::exchange(other.id_, 0);
    }
    return *this;
}

ShaderProgram::~ShaderProgram() {
    if (id_ != 0) gl_->DeleteProgram(id_);
}

GLint ShaderProgram::uniform(const char* name) const {
    return gl_->GetUniformLocation(id_, name);
}

}  // namespace latticeskin::gl
