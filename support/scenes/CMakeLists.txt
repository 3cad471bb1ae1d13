# The scenes the turntable and the viewer draw, and the benchmark times. latticeskin_demo links
# no GL library (the programs pick OSMesa/EGL or GLFW): a character through the character layer
# on the GPU path (gl::CharacterBuffers), the RBF bend of Table 1, the stage (orbit camera,
# light, floor), and the benchmark's synthetic scene (a cylinder in a bending lattice).
add_library(latticeskin_demo STATIC
    src/bend_scene.cpp src/bending_cylinder.cpp src/character_scene.cpp
    src/scene.cpp src/stage.cpp)
target_include_directories(latticeskin_demo PUBLIC include)
target_link_libraries(latticeskin_demo
    PUBLIC latticeskin::gl latticeskin::offline latticeskin::procedural latticeskin_image
    PRIVATE latticeskin::gltf latticeskin_scenarios)
latticeskin_compile_defaults(latticeskin_demo)
