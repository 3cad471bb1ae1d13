# Controlling mechanisms (paper §6): the controller stack, the skeletal lattice (glTF skins
# drive the control points), RBF, DMFFD retargeting, mass-spring, the co-rotational FEM. Their
# fits and factorisations are built offline (offline/; the FEM's voxel builder in
# src/fem_builder.cpp); this layer applies them per frame.
latticeskin_library(control GL_FREE
    SOURCES
        src/controller.cpp
        src/dmffd.cpp
        src/fem.cpp
        src/fem_builder.cpp
        src/mass_spring.cpp
        src/rbf.cpp
        src/skeletal.cpp
    PUBLIC_DEPS latticeskin::lattice)
