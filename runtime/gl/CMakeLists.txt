# The OpenGL 3.3 module: the shader contract (shaders/*.glsl, embedded at build time and
# installed in share/latticeskin/shaders/), the renderer's own programs built on it (shaders/
# *.vert, *.frag), GPU buffers with dirty-range uploads, drawing and transform-feedback
# readback. It links no GL library: entry points come from the caller's GetProcAddress.
include(${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake)

latticeskin_library(gl GL_FREE COMPONENT gl
    SOURCES
        src/character_buffers.cpp
        src/deform_once.cpp
        src/deformer_buffers.cpp
        src/functions.cpp
        src/instance_batch.cpp
        src/lattice_mesh.cpp
        src/mesh_buffers.cpp
        src/path_check.cpp
        src/program.cpp
        src/programs.cpp
        src/renderer.cpp
        src/shader_contract.cpp
        src/state_guard.cpp
        src/triangle_partition.cpp
    PUBLIC_DEPS latticeskin::common latticeskin::character glm::glm)

set(contract_files instances.glsl lattice.glsl ffd_uniform.glsl ffd_buffer.glsl ffd_texture.glsl
    ffd_packed.glsl ffd_exact.glsl ffd.glsl skin.glsl skin_packed.glsl blend.glsl)
latticeskin_embed_shaders(latticeskin_gl ${PROJECT_SOURCE_DIR}/shaders ${contract_files}
    ffd.vert lbs.vert blend.vert passthrough.vert cage.vert deform.comp srgb.glsl lit.frag flat.frag)
list(TRANSFORM contract_files PREPEND ${PROJECT_SOURCE_DIR}/shaders/)
install(FILES ${contract_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/latticeskin/shaders)
