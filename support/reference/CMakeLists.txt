# The reference-file reader shared by the conformance tests and the benchmark (not installed).
add_library(latticeskin_reference STATIC reference.cpp)
target_include_directories(latticeskin_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(latticeskin_reference PUBLIC latticeskin::character PRIVATE nlohmann_json::nlohmann_json)
latticeskin_compile_defaults(latticeskin_reference)
