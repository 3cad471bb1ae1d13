# What an engine writes: its own shaders on the shader contract, the library's buffers. The
# offscreen context and PNG writing (support/) stand in for the engine's window.
latticeskin_program(latticeskin-engine-draw SOURCES main.cpp
    LIBS latticeskin::gl latticeskin::offline latticeskin::gltf latticeskin::procedural
        latticeskin_offscreen
        latticeskin_image)
