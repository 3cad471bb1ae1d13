# Skeletal control of the lattice for glTF characters (paper §6.2-6.3): the offline set-up
# (lattice fit, embedding, per-bone control-point coefficients, per-vertex choice between
# lattice and direct skinning) and the per-frame instance.
latticeskin_library(character GL_FREE
    SOURCES
        src/bake.cpp
        src/fem_body.cpp
        src/instance.cpp
        src/refinement.cpp
        src/setup.cpp
    PUBLIC_DEPS latticeskin::anim latticeskin::control latticeskin::lattice latticeskin::refine)
