latticeskin_program(latticeskin-bench INSTALL
    SOURCES main.cpp bench.cpp suite_machine.cpp suite_effd.cpp suite_refine.cpp suite_anim.cpp
        suite_control.cpp suite_skin.cpp suite_crowd.cpp suite_bake.cpp
    LIBS latticeskin::offline latticeskin::gltf latticeskin::procedural latticeskin_reference
        latticeskin_scenarios latticeskin_cli nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(latticeskin-bench PRIVATE
    LATTICESKIN_DEFAULT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    LATTICESKIN_ISA_NAME="${LATTICESKIN_ISA}")
if(LATTICESKIN_BUILD_GL)
    target_sources(latticeskin-bench PRIVATE suite_gpu.cpp)
    target_link_libraries(latticeskin-bench PRIVATE latticeskin_offscreen latticeskin_demo)
    target_compile_definitions(latticeskin-bench PRIVATE LATTICESKIN_BENCH_GPU)
endif()
