latticeskin_program(latticeskin-bake INSTALL
    SOURCES main.cpp ../common/lattice_arguments.cpp
    LIBS latticeskin::gltf latticeskin::offline latticeskin::procedural latticeskin_cli)
target_include_directories(latticeskin-bake PRIVATE ../common)
