# The programs that render: the offscreen turntable and the windowed viewer, on the scenes of
# support/scenes.
add_subdirectory(turntable)
add_subdirectory(viewer)
