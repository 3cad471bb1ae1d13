# Mesh refinement (paper §5): adaptive midpoint subdivision forest over an embedded mesh.
latticeskin_library(refine GL_FREE
    SOURCES
        src/cell_bounds.cpp
        src/criterion.cpp
        src/emitter.cpp
        src/forest.cpp
        src/frame_bounds.cpp
        src/refine_instance.cpp
        src/refine_mesh.cpp
        src/refine_vertex.cpp
    PUBLIC_DEPS latticeskin::common latticeskin::lattice glm::glm)
