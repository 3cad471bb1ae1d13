// Saves the GL state the renderer changes (the list in renderer.h) and restores it on scope
// exit, so an engine's state survives every call.
#pragma once

#include <array>

#include "latticeskin/gl/functions.h"

namespace latticeskin::gl {

class StateGuard {
public:
    // `texture_units` units from first_texture_unit (at most kMaxTextureUnits); with
    // `storage_buffer`, also shader storage buffer binding 0 (generic and indexed; GL 4.3).
    StateGuard(const GlFunctions& gl, GLuint first_uniform_binding, GLuint first_texture_unit,
               int texture_units = 5, bool storage_buffer = false);
    static constexpr int kMaxTextureUnits = 13;
    StateGuard(const StateGuard&) = delete;
    StateGuard& operator=(const StateGuard&) = delete;
    ~StateGuard();

private:
    struct IndexedBuffer {
        GLint buffer = 0;
        GLint start = 0;
        GLint size = 0;
    };
    struct TextureUnit {
        GLint texture_2d = 0;
        GLint texture_3d = 0;
        GLint texture_buffer = 0;
    };

    const GlFunctions& gl_;
    GLuint first_uniform_binding_;
    GLuint first_texture_unit_;
    GLint program_ = 0;
    GLint vertex_array_ = 0;
    GLint array_buffer_ = 0;
    GLint copy_write_buffer_ = 0;
    GLint pixel_unpack_buffer_ = 0;
    GLint uniform_buffer_ = 0;
    GLint feedback_buffer_ = 0;
    GLint active_texture_ = 0;
    GLint depth_func_ = 0;
    GLint depth_mask_ = 0;
    GLint front_face_ = 0;
    GLint cull_face_mode_ = 0;
    GLint polygon_mode_[2] = {};
    GLfloat polygon_offset_factor_ = 0;
    GLfloat polygon_offset_units_ = 0;
    std::array<GLint, 8> unpack_{};
    std::array<GLboolean, 6> enabled_{};
    std::array<GLint, 6> blend_{};  // functions and equations
    std::array<IndexedBuffer, 2> uniform_bindings_{};
    IndexedBuffer feedback_binding_{};
    int unit_count_ = 0;
    std::array<TextureUnit, kMaxTextureUnits> units_{};
    bool storage_buffer_ = false;
    GLint storage_generic_ = 0;
    IndexedBuffer storage_binding_{};
};

}  // namespace latticeskin::gl
