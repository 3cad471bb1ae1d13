#include "state_guard.h"

namespace latticeskin::gl {

namespace {

constexpr std::array<GLenum, 6> kCapabilities = {GL_DEPTH_TEST,          GL_CULL_FACE,
                                                 GL_RASTERIZER_DISCARD,  GL_POLYGON_OFFSET_FILL,
                                                 GL_POLYGON_OFFSET_LINE, GL_BLEND};
constexpr std::array<GLenum, 6> kBlendParameters = {GL_BLEND_SRC_RGB,      GL_BLEND_DST_RGB,
                                                    GL_BLEND_SRC_ALPHA,    GL_BLEND_DST_ALPHA,
                                                    GL_BLEND_EQUATION_RGB, GL_BLEND_EQUATION_ALPHA};
constexpr std::array<GLenum, 8> kUnpackParameters = {
    GL_UNPACK_SWAP_BYTES, GL_UNPACK_LSB_FIRST,   GL_UNPACK_ROW_LENGTH,  GL_UNPACK_IMAGE_HEIGHT,
    GL_UNPACK_SKIP_ROWS,  GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SKIP_IMAGES, GL_UNPACK_ALIGNMENT};

}  // namespace

StateGuard::StateGuard(const GlFunctions& gl, GLuint first_uniform_binding,
                       GLuint first_texture_unit, int texture_units, bool storage_buffer)
    : gl_(gl),
      first_uniform_binding_(first_uniform_binding),
      first_texture_unit_(first_texture_unit),
      unit_count_(texture_units),
      storage_buffer_(storage_buffer) {
    gl.GetIntegerv(GL_CURRENT_PROGRAM, &program_);
    gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &vertex_array_);
    gl.GetIntegerv(GL_ARRAY_BUFFER_BINDING, &array_buffer_);
    gl.GetIntegerv(GL_COPY_WRITE_BUFFER_BINDING, &copy_write_buffer_);
    gl.GetIntegerv(GL_PIXEL_UNPACK_BUFFER_BINDING, &pixel_unpack_buffer_);
    gl.GetIntegerv(GL_UNIFORM_BUFFER_BINDING, &uniform_buffer_);
    gl.GetIntegerv(GL_TRANSFORM_FEEDBACK_BUFFER_BINDING, &feedback_buffer_);
    gl.GetIntegerv(GL_ACTIVE_TEXTURE, &active_texture_);
    gl.GetIntegerv(GL_DEPTH_FUNC, &depth_func_);
    gl.GetIntegerv(GL_DEPTH_WRITEMASK, &depth_mask_);
    gl.GetIntegerv(GL_FRONT_FACE, &front_face_);
    gl.GetIntegerv(GL_CULL_FACE_MODE, &cull_face_mode_);
    gl.GetIntegerv(GL_POLYGON_MODE, polygon_mode_);
    gl.GetFloatv(GL_POLYGON_OFFSET_FACTOR, &polygon_offset_factor_);
    gl.GetFloatv(GL_POLYGON_OFFSET_UNITS, &polygon_offset_units_);
    for (std::size_t i = 0; i < kUnpackParameters.size(); ++i) {
        gl.GetIntegerv(kUnpackParameters[i], &unpack_[i]);
    }
    for (std::size_t i = 0; i < kCapabilities.size(); ++i)
        enabled_[i] = gl.IsEnabled(kCapabilities[i]);
    for (std::size_t i = 0; i < kBlendParameters.size(); ++i)
        gl.GetIntegerv(kBlendParameters[i], &blend_[i]);
    for (GLuint i = 0; i < uniform_bindings_.size(); ++i) {
        IndexedBuffer& binding = uniform_bindings_[i];
        gl.GetIntegeri_v(GL_UNIFORM_BUFFER_BINDING, first_uniform_binding + i, &binding.buffer);
        gl.GetIntegeri_v(GL_UNIFORM_BUFFER_START, first_uniform_binding + i, &binding.start);
        gl.GetIntegeri_v(GL_UNIFORM_BUFFER_SIZE, first_uniform_binding + i, &binding.size);
    }
    gl.GetIntegeri_v(GL_TRANSFORM_FEEDBACK_BUFFER_BINDING, 0, &feedback_binding_.buffer);
    gl.GetIntegeri_v(GL_TRANSFORM_FEEDBACK_BUFFER_START, 0, &feedback_binding_.start);
    gl.GetIntegeri_v(GL_TRANSFORM_FEEDBACK_BUFFER_SIZE, 0, &feedback_binding_.size);
    if (storage_buffer) {
        gl.GetIntegerv(GL_SHADER_STORAGE_BUFFER_BINDING, &storage_generic_);
        gl.GetIntegeri_v(GL_SHADER_STORAGE_BUFFER_BINDING, 0, &storage_binding_.buffer);
        gl.GetIntegeri_v(GL_SHADER_STORAGE_BUFFER_START, 0, &storage_binding_.start);
        gl.GetIntegeri_v(GL_SHADER_STORAGE_BUFFER_SIZE, 0, &storage_binding_.size);
    }
    for (GLuint i = 0; i < GLuint(unit_count_); ++i) {
        gl.ActiveTexture(GL_TEXTURE0 + first_texture_unit + i);
        gl.GetIntegerv(GL_TEXTURE_BINDING_2D, &units_[i].texture_2d);
        gl.GetIntegerv(GL_TEXTURE_BINDING_3D, &units_[i].texture_3d);
        gl.GetIntegerv(GL_TEXTURE_BINDING_BUFFER, &units_[i].texture_buffer);
    }
    gl.ActiveTexture(static_cast<GLenum>(active_texture_));
}

StateGuard::~StateGuard() {
    const GlFunctions& gl = gl_;
    const auto restore_indexed = [&](GLenum target, GLuint index, const IndexedBuffer& binding) {
        if (binding.size > 0) {
            gl.BindBufferRange(target, index, static_cast<GLuint>(binding.buffer), binding.start,
                               binding.size);
        } else {
            gl.BindBufferBase(target, index, static_cast<GLuint>(binding.buffer));
        }
    };
    for (GLuint i = 0; i < uniform_bindings_.size(); ++i) {
        restore_indexed(GL_UNIFORM_BUFFER, first_uniform_binding_ + i, uniform_bindings_[i]);
    }
    restore_indexed(GL_TRANSFORM_FEEDBACK_BUFFER, 0, feedback_binding_);
    if (storage_buffer_) {
        restore_indexed(GL_SHADER_STORAGE_BUFFER, 0, storage_binding_);
        gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, static_cast<GLuint>(storage_generic_));
    }
    // The indexed binds also set the generic bindings, so those come after them.
    gl.BindBuffer(GL_UNIFORM_BUFFER, static_cast<GLuint>(uniform_buffer_));
    gl.BindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, static_cast<GLuint>(feedback_buffer_));
    gl.BindBuffer(GL_ARRAY_BUFFER, static_cast<GLuint>(array_buffer_));
    gl.BindBuffer(GL_COPY_WRITE_BUFFER, static_cast<GLuint>(copy_write_buffer_));
    gl.BindBuffer(GL_PIXEL_UNPACK_BUFFER, static_cast<GLuint>(pixel_unpack_buffer_));
    for (GLuint i = 0; i < GLuint(unit_count_); ++i) {
        gl.ActiveTexture(GL_TEXTURE0 + first_texture_unit_ + i);
        gl.BindTexture(GL_TEXTURE_2D, static_cast<GLuint>(units_[i].texture_2d));
        gl.BindTexture(GL_TEXTURE_3D, static_cast<GLuint>(units_[i].texture_3d));
        gl.BindTexture(GL_TEXTURE_BUFFER, static_cast<GLuint>(units_[i].texture_buffer));
    }
    gl.ActiveTexture(static_cast<GLenum>(active_texture_));
    for (std::size_t i = 0; i < kUnpackParameters.size(); ++i) {
        gl.PixelStorei(kUnpackParameters[i], unpack_[i]);
    }
    for (std::size_t i = 0; i < kCapabilities.size(); ++i) {
        if (enabled_[i] == GL_TRUE) {
            gl.Enable(kCapabilities[i]);
        } else {
            gl.Disable(kCapabilities[i]);
        }
    }
    gl.BlendFuncSeparate(static_cast<GLenum>(blend_[0]), static_cast<GLenum>(blend_[1]),
                         static_cast<GLenum>(blend_[2]), static_cast<GLenum>(blend_[3]));
    gl.BlendEquationSeparate(static_cast<GLenum>(blend_[4]), static_cast<GLenum>(blend_[5]));
    gl.DepthFunc(static_cast<GLenum>(depth_func_));
    gl.DepthMask(depth_mask_ != 0 ? GL_TRUE : GL_FALSE);
    gl.FrontFace(static_cast<GLenum>(front_face_));
    gl.CullFace(static_cast<GLenum>(cull_face_mode_));
    gl.PolygonMode(GL_FRONT_AND_BACK, static_cast<GLenum>(polygon_mode_[0]));
    gl.PolygonOffset(polygon_offset_factor_, polygon_offset_units_);
    gl.BindVertexArray(static_cast<GLuint>(vertex_array_));
    gl.UseProgram(static_cast<GLuint>(program_));
}

}  // namespace latticeskin::gl
