# GL tests run under OSMesa (llvmpipe) in the normal suite: no display needed (the viewer's
# smoke test runs it under xvfb-run).
add_library(latticeskin_gl_test_support STATIC gl_test_support.cpp)
target_link_libraries(latticeskin_gl_test_support
    PUBLIC latticeskin_offscreen latticeskin_demo latticeskin_test_support latticeskin::offline)
latticeskin_compile_defaults(latticeskin_gl_test_support)

# The shader contract's SPIR-V check needs glslangValidator (glslang-tools, scripts/install-deps):
# the test fails, saying so, where it is missing.
find_program(LATTICESKIN_GLSLANG_VALIDATOR glslangValidator)
# The turntable's animated WebP is read back by webpmux (the webp package, scripts/install-deps):
# the test fails, saying so, where it is missing.
find_program(LATTICESKIN_WEBPMUX webpmux)
latticeskin_test(gl
    SOURCES test_deform.cpp test_render.cpp test_errors.cpp test_backends.cpp test_character.cpp
        test_samples.cpp test_turntable.cpp test_contract.cpp test_materials.cpp
    LIBS latticeskin_gl_test_support latticeskin::gltf latticeskin::procedural
        latticeskin_allocation_counter nlohmann_json::nlohmann_json
    FIXTURES builtin_bakes)
target_include_directories(test-gl SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
target_compile_definitions(test-gl PRIVATE
    LATTICESKIN_TURNTABLE="$<TARGET_FILE:latticeskin-turntable>"
    LATTICESKIN_VIEWER="$<TARGET_FILE:latticeskin-viewer>"
    LATTICESKIN_ENGINE_DRAW="$<TARGET_FILE:latticeskin-engine-draw>"
    LATTICESKIN_GLSLANG_VALIDATOR="$<$<BOOL:${LATTICESKIN_GLSLANG_VALIDATOR}>:${LATTICESKIN_GLSLANG_VALIDATOR}>"
    LATTICESKIN_WEBPMUX="$<$<BOOL:${LATTICESKIN_WEBPMUX}>:${LATTICESKIN_WEBPMUX}>")
add_dependencies(test-gl latticeskin-turntable latticeskin-viewer latticeskin-engine-draw)
# The turntable's report is checked against latticeskin-inspect's dumps where the tools are built.
if(TARGET latticeskin-inspect)
    target_compile_definitions(test-gl PRIVATE
        LATTICESKIN_INSPECT="$<TARGET_FILE:latticeskin-inspect>")
    add_dependencies(test-gl latticeskin-inspect)
endif()
# Under LeakSanitizer the viewer runs with Mesa's GLX driver preloaded: XCloseDisplay (in
# glfwTerminate) unloads the driver it dlopened, and memory the driver still holds in its globals
# then looks leaked, from a module LSan can no longer name (so no suppression can match it).
# Preloaded, it stays mapped and its memory reachable; leaks of ours are still reported.
if(LATTICESKIN_SANITIZE)
    find_file(LATTICESKIN_MESA_GLX_DRIVER swrast_dri.so
        PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri /usr/lib/dri NO_DEFAULT_PATH)
    if(LATTICESKIN_MESA_GLX_DRIVER)
        target_compile_definitions(test-gl PRIVATE
            LATTICESKIN_VIEWER_PRELOAD="${LATTICESKIN_MESA_GLX_DRIVER}")
    endif()
endif()
# Its own program, since Mesa reads the version override once per process.
latticeskin_test(gl_old_context SOURCES test_old_context.cpp LIBS latticeskin::gl PkgConfig::OSMESA)
