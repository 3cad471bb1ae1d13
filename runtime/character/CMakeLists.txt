# Skeletal control of the lattice for glTF characters (paper §6.2-6.3): the asset (built offline:
# lattice fit, embedding, per-bone control-point coefficients, per-vertex choice between lattice
# and direct skinning), bake loading and the per-frame instance.
latticeskin_library(character GL_FREE
    SOURCES
        src/asset.cpp
        src/bake.cpp
        src/instance.cpp
        src/refinement.cpp
    PUBLIC_DEPS latticeskin::anim latticeskin::control latticeskin::lattice latticeskin::refine)
# Bake loading assembles refinement meshes through refine's access struct.
target_include_directories(latticeskin_character PRIVATE ${PROJECT_SOURCE_DIR}/runtime/refine/src)
