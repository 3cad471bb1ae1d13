# latticeskin-table1: Table 1 and Plate 1 of the paper for the built-in models and any glTF.
latticeskin_program(latticeskin-table1 INSTALL
    SOURCES main.cpp model_mesh.cpp
    LIBS latticeskin::gltf latticeskin::anim latticeskin_scenarios nlohmann_json::nlohmann_json)
if(LATTICESKIN_BUILD_GL)
    target_sources(latticeskin-table1 PRIVATE plate.cpp)
    target_link_libraries(latticeskin-table1 PRIVATE latticeskin_offscreen latticeskin_image)
    target_compile_definitions(latticeskin-table1 PRIVATE LATTICESKIN_TABLE1_IMAGES)
endif()
