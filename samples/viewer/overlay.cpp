#include "overlay.h"

#include <cstdint>

#include <latticeskin/demo/font.h>
#include <latticeskin/gl/program.h>

namespace latticeskin::viewer {

namespace {

using demo::kGlyphHeight;
using demo::kGlyphWidth;
constexpr int kCellWidth = kGlyphWidth + 1;
constexpr int kCellHeight = kGlyphHeight + 3;
constexpr int kMargin = 6;  // font pixels around the text

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec2 pixel;
layout(location = 1) in vec4 color;
uniform vec4 viewport;  // width, height
out vec4 v_color;
void main() {
    gl_Position = vec4(2.0 * pixel.x / viewport.x - 1.0, 1.0 - 2.0 * pixel.y / viewport.y, 0.0,
                       1.0);
    v_color = color;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec4 v_color;
out vec4 fragment;
void main() { fragment = v_color; }
)";

struct Vertex {
    float x, y;
    float r, g, b, a;
};

void add_quad(std::vector<Vertex>& out, float x0, float y0, float x1, float y1,
              const glm::vec4& color) {
    const Vertex corners[4] = {{x0, y0, color.r, color.g, color.b, color.a},
                               {x1, y0, color.r, color.g, color.b, color.a},
                               {x1, y1, color.r, color.g, color.b, color.a},
                               {x0, y1, color.r, color.g, color.b, color.a}};
    for (const int i : {0, 1, 2, 0, 2, 3})
        out.push_back(corners[i]);
}

}  // namespace

struct Overlay::State {
    const gl::GlFunctions* gl = nullptr;
    gl::ShaderProgram program;
    GLint viewport = -1;
    GLuint vertex_array = 0;
    GLuint buffer = 0;
    std::vector<Vertex> vertices;

    State(const gl::GlFunctions& functions, gl::ShaderProgram built)
        : gl(&functions), program(std::move(built)) {}
    ~State() {
        if (buffer != 0) gl->DeleteBuffers(1, &buffer);
        if (vertex_array != 0) gl->DeleteVertexArrays(1, &vertex_array);
    }
};

Result<Overlay> Overlay::create(const gl::GlFunctions& gl) {
    const gl::ShaderSource vertex[] = {{"overlay.vert", kVertexShader}};
    const gl::ShaderSource fragment[] = {{"overlay.frag", kFragmentShader}};
    Result<gl::ShaderProgram> program =
        gl::ShaderProgram::build(gl, "overlay", gl::ProgramSources{vertex, fragment, {}, {}});
    if (!program) return program.status();
    auto state = std::make_unique<State>(gl, std::move(program).value());
    state->viewport = state->program.uniform("viewport");
    gl.GenVertexArrays(1, &state->vertex_array);
    gl.GenBuffers(1, &state->buffer);
    gl.BindVertexArray(state->vertex_array);
    gl.BindBuffer(GL_ARRAY_BUFFER, state->buffer);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                           reinterpret_cast<const void*>(2 * sizeof(float)));
    gl.BindVertexArray(0);
    if (const GLenum error = gl.GetError(); error != GL_NO_ERROR)
        return Status(StatusCode::unavailable,
                      format("overlay: GL error %s", gl::gl_error_name(error)));
    return Overlay(std::move(state));
}

Overlay::Overlay(std::unique_ptr<State> state) : state_(std::move(state)) {}
Overlay::Overlay(Overlay&&) noexcept = default;
Overlay& Overlay::operator=(Overlay&&) noexcept = default;
Overlay::~Overlay() = default;

Status Overlay::draw(const std::vector<Line>& lines, Corner corner, int width, int height,
                     int scale) {
    State& s = *state_;
    const gl::GlFunctions& gl = *s.gl;
    const float unit = float(scale);
    std::size_t columns = 0;
    for (const Line& line : lines)
        columns = std::max(columns, line.text.size());
    const float panel_height = unit * float(2 * kMargin + int(lines.size()) * kCellHeight);
    const float panel_top = corner == Corner::top_left ? 0.0f : float(height) - panel_height;
    s.vertices.clear();
    add_quad(s.vertices, 0, panel_top, unit * float(2 * kMargin + int(columns) * kCellWidth),
             panel_top + panel_height, glm::vec4(0.05f, 0.06f, 0.08f, 1.0f));
    for (std::size_t l = 0; l < lines.size(); ++l) {
        const float top = panel_top + unit * float(kMargin + int(l) * kCellHeight);
        for (std::size_t i = 0; i < lines[l].text.size(); ++i) {
            const demo::GlyphRows& bitmap = demo::glyph(lines[l].text[i]);
            const float left = unit * float(kMargin + int(i) * kCellWidth);
            for (int row = 0; row < kGlyphHeight; ++row) {
                for (int column = 0; column < kGlyphWidth; ++column) {
                    if ((bitmap[std::size_t(row)] & (1u << (kGlyphWidth - 1 - column))) == 0)
                        continue;
                    const float x = left + unit * float(column);
                    const float y = top + unit * float(row);
                    add_quad(s.vertices, x, y, x + unit, y + unit, lines[l].color);
                }
            }
        }
    }
    const GLboolean depth = gl.IsEnabled(GL_DEPTH_TEST);
    const GLboolean cull = gl.IsEnabled(GL_CULL_FACE);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_CULL_FACE);
    gl.UseProgram(s.program.id());
    gl.Uniform4f(s.viewport, float(width), float(height), 0.0f, 0.0f);
    gl.BindVertexArray(s.vertex_array);
    gl.BindBuffer(GL_ARRAY_BUFFER, s.buffer);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(s.vertices.size() * sizeof(Vertex)),
                  s.vertices.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_TRIANGLES, 0, GLsizei(s.vertices.size()));
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    if (depth == GL_TRUE) gl.Enable(GL_DEPTH_TEST);
    if (cull == GL_TRUE) gl.Enable(GL_CULL_FACE);
    if (const GLenum error = gl.GetError(); error != GL_NO_ERROR)
        return Status(StatusCode::unavailable,
                      format("overlay: GL error %s", gl::gl_error_name(error)));
    return {};
}

}  // namespace latticeskin::viewer
