# Hand-written glTF documents and models built in code, shared with the robustness tests and
# the fuzz seed generators.
add_library(latticeskin_test_gltf STATIC raw_gltf.cpp models.cpp)
target_include_directories(latticeskin_test_gltf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(latticeskin_test_gltf PUBLIC latticeskin::gltf nlohmann_json::nlohmann_json)
latticeskin_compile_defaults(latticeskin_test_gltf)

latticeskin_test(gltf
    SOURCES
        test_accessors.cpp
        test_materials.cpp
        test_warnings.cpp
        test_closed_form.cpp
        test_writer.cpp
        test_markers.cpp
        test_shared_models.cpp
        test_inspect.cpp
    LIBS latticeskin_test_gltf latticeskin::character latticeskin::procedural)
target_compile_definitions(test-gltf PRIVATE
    LATTICESKIN_INSPECT="$<TARGET_FILE:latticeskin-inspect>"
    LATTICESKIN_BAKE="$<TARGET_FILE:latticeskin-bake>")
add_dependencies(test-gltf latticeskin-inspect latticeskin-bake)

# The shared sample models against the independent reference outputs (three.js).
latticeskin_test(gltf_conformance
    SOURCES test_conformance.cpp
    LIBS latticeskin::gltf nlohmann_json::nlohmann_json
    LABELS conformance)
