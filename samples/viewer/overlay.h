// The viewer's on-screen text: lines of a built-in 5x7 bitmap font (upper case, digits and
// common punctuation; lower case is shown in upper case, anything else as '?') over a dark
// panel in a corner of the view, each lit font pixel a small quad. No texture, no font file.
// Made and drawn with the GL context current; destroy it with the context current too.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/vec4.hpp>

#include <latticeskin/common/status.h>
#include <latticeskin/gl/functions.h>

namespace latticeskin::viewer {

class Overlay {
public:
    static Result<Overlay> create(const gl::GlFunctions& gl);
    Overlay(Overlay&&) noexcept;
    Overlay& operator=(Overlay&&) noexcept;
    ~Overlay();

    struct Line {
        std::string text;
        glm::vec4 color{0.92f, 0.92f, 0.92f, 1.0f};
    };
    enum class Corner { top_left, bottom_left };
    // Draws `lines`, each in its colour, in a corner of the bound framebuffer of width x height
    // pixels, font pixels `scale` screen pixels wide.
    Status draw(const std::vector<Line>& lines, Corner corner, int width, int height,
                int scale = 2);

private:
    struct State;
    explicit Overlay(std::unique_ptr<State> state);
    std::unique_ptr<State> state_;
};

}  // namespace latticeskin::viewer
