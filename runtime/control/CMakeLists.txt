# Controlling mechanisms (paper §6): the controller stack, the skeletal lattice (glTF skins
# drive the control points), RBF, DMFFD retargeting, mass-spring. Their fits and factorisations
# are built offline (offline/); this layer applies them per frame.
latticeskin_library(control GL_FREE
    SOURCES
        src/controller.cpp
        src/dmffd.cpp
        src/mass_spring.cpp
        src/rbf.cpp
        src/skeletal.cpp
    PUBLIC_DEPS latticeskin::lattice)
