// The OpenGL 3.3 core entry points latticeskin uses, loaded through the caller's
// GetProcAddress (OSMesaGetProcAddress, eglGetProcAddress, glfwGetProcAddress, ...): the module
// links no GL library, so it works under whatever created the context.
//
// This header includes <GL/glcorearb.h> for the GL types; renderer.h does not, so an engine
// with its own loader includes only that one.
#pragma once

#include <GL/glcorearb.h>

#include <string>

#include "latticeskin/common/status.h"

namespace latticeskin::gl {

// What every GetProcAddress returns (OSMESAproc, __eglMustCastToProperFunctionPointerType and
// GLFWglproc are all this type).
using GlProc = void (*)();
using GetProcAddress = GlProc (*)(const char* name);

// X(type, name): one line per entry point, loaded as "gl" #name.
#define LATTICESKIN_GL_FUNCTIONS(X)                                            \
    X(PFNGLGETSTRINGPROC, GetString)                                           \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                       \
    X(PFNGLGETINTEGERI_VPROC, GetIntegeri_v)                                   \
    X(PFNGLGETFLOATVPROC, GetFloatv)                                           \
    X(PFNGLGETERRORPROC, GetError)                                             \
    X(PFNGLISENABLEDPROC, IsEnabled)                                           \
    X(PFNGLENABLEPROC, Enable)                                                 \
    X(PFNGLDISABLEPROC, Disable)                                               \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                           \
    X(PFNGLDEPTHMASKPROC, DepthMask)                                           \
    X(PFNGLFRONTFACEPROC, FrontFace)                                           \
    X(PFNGLCULLFACEPROC, CullFace)                                             \
    X(PFNGLPOLYGONMODEPROC, PolygonMode)                                       \
    X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                   \
    X(PFNGLVIEWPORTPROC, Viewport)                                             \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                         \
    X(PFNGLCLEARPROC, Clear)                                                   \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                       \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                         \
    X(PFNGLFINISHPROC, Finish)                                                 \
    X(PFNGLCREATESHADERPROC, CreateShader)                                     \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                     \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                   \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                       \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                             \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                     \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                   \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                     \
    X(PFNGLDETACHSHADERPROC, DetachShader)                                     \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                       \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                     \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                           \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                   \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                         \
    X(PFNGLTRANSFORMFEEDBACKVARYINGSPROC, TransformFeedbackVaryings)           \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                         \
    X(PFNGLGETUNIFORMBLOCKINDEXPROC, GetUniformBlockIndex)                     \
    X(PFNGLUNIFORMBLOCKBINDINGPROC, UniformBlockBinding)                       \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                           \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                           \
    X(PFNGLUNIFORM3IPROC, Uniform3i)                                           \
    X(PFNGLUNIFORM3FPROC, Uniform3f)                                           \
    X(PFNGLUNIFORM4FPROC, Uniform4f)                                           \
    X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                             \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                             \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                         \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                   \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                         \
    X(PFNGLBUFFERDATAPROC, BufferData)                                         \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                   \
    X(PFNGLGETBUFFERSUBDATAPROC, GetBufferSubData)                             \
    X(PFNGLBINDBUFFERBASEPROC, BindBufferBase)                                 \
    X(PFNGLBINDBUFFERRANGEPROC, BindBufferRange)                               \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                               \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                         \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                               \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)               \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                       \
    X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)                     \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                         \
    X(PFNGLDRAWELEMENTSPROC, DrawElements)                                     \
    X(PFNGLDRAWELEMENTSINSTANCEDPROC, DrawElementsInstanced)                   \
    X(PFNGLBEGINTRANSFORMFEEDBACKPROC, BeginTransformFeedback)                 \
    X(PFNGLENDTRANSFORMFEEDBACKPROC, EndTransformFeedback)                     \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                       \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                 \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                       \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                   \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                         \
    X(PFNGLTEXIMAGE3DPROC, TexImage3D)                                         \
    X(PFNGLTEXSUBIMAGE3DPROC, TexSubImage3D)                                   \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                   \
    X(PFNGLTEXBUFFERPROC, TexBuffer)                                           \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                               \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                         \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                               \
    X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)               \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                 \
    X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                             \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                       \
    X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                             \
    X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                       \
    X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample) \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                               \
    X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                           \
    X(PFNGLBLENDEQUATIONSEPARATEPROC, BlendEquationSeparate)

// OpenGL 4.3 entry points (compute shaders), loaded when the context is 4.3 or newer and null
// otherwise.
#define LATTICESKIN_GL43_FUNCTIONS(X)            \
    X(PFNGLDISPATCHCOMPUTEPROC, DispatchCompute) \
    X(PFNGLMEMORYBARRIERPROC, MemoryBarrier)

struct GlFunctions {
#define LATTICESKIN_GL_DECLARE(type, name) type name = nullptr;
    LATTICESKIN_GL_FUNCTIONS(LATTICESKIN_GL_DECLARE)
    LATTICESKIN_GL43_FUNCTIONS(LATTICESKIN_GL_DECLARE)
#undef LATTICESKIN_GL_DECLARE
    bool compute = false;  // the 4.3 entry points are there
};

// The version of the current context, parsed from GL_VERSION.
struct GlVersion {
    int major = 0;
    int minor = 0;
    bool core_profile = false;  // false also for an OpenGL ES context
    String description;  // "4.5 (Core Profile) Mesa 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits)"
};

// Checks that a context is current and is OpenGL 3.3 or newer, then loads every entry point
// (the 4.3 ones where the context has them).
// Errors (StatusCode::unavailable): no current context, OpenGL < 3.3 or OpenGL ES (the message
// says which version was found and how to ask for 3.3 core), or a missing entry point.
Result<GlFunctions> load_gl_functions(GetProcAddress get_proc_address,
                                      GlVersion* version = nullptr);

// "GL_INVALID_OPERATION" etc., for messages.
const char* gl_error_name(GLenum error);

}  // namespace latticeskin::gl
