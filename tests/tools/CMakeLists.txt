# The programs' command-line conventions (--help, exit statuses, progress, the turntable's output
# folder), run as processes.
latticeskin_test(tools SOURCES test_tools.cpp LIBS FIXTURES builtin_bakes)
target_compile_definitions(test-tools PRIVATE
    LATTICESKIN_INSPECT="$<TARGET_FILE:latticeskin-inspect>"
    LATTICESKIN_BAKE="$<TARGET_FILE:latticeskin-bake>"
    LATTICESKIN_BENCH="$<TARGET_FILE:latticeskin-bench>")
add_dependencies(test-tools latticeskin-inspect latticeskin-bake latticeskin-bench)
if(LATTICESKIN_BUILD_GL)
    target_compile_definitions(test-tools PRIVATE
        LATTICESKIN_TURNTABLE="$<TARGET_FILE:latticeskin-turntable>"
        LATTICESKIN_VIEWER="$<TARGET_FILE:latticeskin-viewer>")
    add_dependencies(test-tools latticeskin-turntable latticeskin-viewer)
endif()
