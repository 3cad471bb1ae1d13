# The programs that render: the offscreen turntable and the windowed viewer, on the scenes of
# support/scenes, and engine_draw, which draws a character with its own shaders on the shader
# contract.
add_subdirectory(turntable)
add_subdirectory(viewer)
add_subdirectory(engine_draw)
