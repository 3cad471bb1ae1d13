# Skinned, animated models built in code (tests, the default asset, the benchmark).
latticeskin_library(procedural GL_FREE
    SOURCES src/creature.cpp src/body.cpp src/assemble.cpp src/skins.cpp src/builtin.cpp
    PUBLIC_DEPS latticeskin::anim)
