latticeskin_program(latticeskin-inspect INSTALL
    SOURCES main.cpp summary.cpp dump.cpp deformer.cpp ../common/lattice_arguments.cpp
    LIBS latticeskin::gltf latticeskin::offline latticeskin_cli nlohmann_json::nlohmann_json)
target_include_directories(latticeskin-inspect PRIVATE ../common)
