# The OpenGL 3.3 module: FFD, skinning and pass-through programs (shaders/ embedded at build
# time), GPU buffers with dirty-range uploads, drawing and transform-feedback readback. It links
# no GL library: entry points come from the caller's GetProcAddress.
include(${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake)

latticeskin_library(gl GL_FREE COMPONENT gl
    SOURCES
        src/deformer_buffers.cpp
        src/functions.cpp
        src/mesh_buffers.cpp
        src/path_check.cpp
        src/program.cpp
        src/programs.cpp
        src/renderer.cpp
        src/state_guard.cpp
    PUBLIC_DEPS latticeskin::common glm::glm)

latticeskin_embed_shaders(latticeskin_gl ${PROJECT_SOURCE_DIR}/shaders
    lattice.glsl ffd_uniform.glsl ffd_buffer.glsl ffd_exact.glsl ffd_texture.glsl skin.glsl
    ffd.vert lbs.vert blend.vert passthrough.vert cage.vert lit.frag flat.frag)
