cmake_minimum_required(VERSION 3.25)
project(latticeskin
    VERSION 0.1.0
    DESCRIPTION "Skeletal animation runtime: glTF skins drive an Extended FFD lattice with adaptive refinement"
    LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# The default build runs on every CPU of its architecture (x86-64: SSE2); the hot kernels
# choose their AVX2+FMA variants at run time (runtime/common/include/latticeskin/common/cpu.h).
# x86-64-v3 makes the whole build require AVX2+FMA (and FMA-contract everything else).
set(LATTICESKIN_ISA "" CACHE STRING
    "-march for our code (x86-64-v2, x86-64-v3, x86-64-v4, native, ...; empty: the compiler's default target)")
set(LATTICESKIN_SANITIZE "" CACHE STRING "Sanitizers for the whole build, e.g. address,undefined or thread")
option(BUILD_SHARED_LIBS "Build the latticeskin libraries as shared libraries (SOVERSION major.minor)" OFF)
option(LATTICESKIN_BUILD_TESTS "Build the doctest suite" ${PROJECT_IS_TOP_LEVEL})
option(LATTICESKIN_BUILD_GLTF
    "Build the glTF importer (tinygltf, nlohmann_json, stb) and the tools and samples, which need it; OFF: the core alone, e.g. to cross-compile it"
    ON)
option(LATTICESKIN_BUILD_GL "Build the OpenGL module and the programs that render" ON)
option(LATTICESKIN_FUZZ "Build the libFuzzer targets (clang only)" OFF)

if(LATTICESKIN_SANITIZE)
    add_compile_options(-fsanitize=${LATTICESKIN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
    add_link_options(-fsanitize=${LATTICESKIN_SANITIZE})
endif()
# The fuzz build (scripts/fuzz, build-fuzz/): every object carries libFuzzer's coverage
# instrumentation and ASan+UBSan; only the fuzz-* programs link libFuzzer's main (tests/fuzz),
# and the importer compiles tinygltf and stb_image itself (importers/gltf).
if(LATTICESKIN_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR LATTICESKIN_SANITIZE)
        message(FATAL_ERROR "LATTICESKIN_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14) "
                            "and brings its own sanitizers (leave LATTICESKIN_SANITIZE empty)")
    endif()
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                        -fno-sanitize-recover=all)
    add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/LatticeskinTargets.cmake)
# The components of the installed package (cmake/latticeskinConfig.cmake.in).
set(LATTICESKIN_PACKAGE_COMPONENTS core offline)
if(LATTICESKIN_BUILD_GLTF)
    list(APPEND LATTICESKIN_PACKAGE_COMPONENTS gltf)
endif()
if(LATTICESKIN_BUILD_GL)
    list(APPEND LATTICESKIN_PACKAGE_COMPONENTS gl)
endif()

find_package(glm CONFIG REQUIRED)
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(Threads REQUIRED)
if(LATTICESKIN_BUILD_GLTF)
    find_package(nlohmann_json 3 CONFIG REQUIRED)
    find_package(TinyGLTF CONFIG REQUIRED)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
elseif(LATTICESKIN_BUILD_GL)
    message(FATAL_ERROR "LATTICESKIN_BUILD_GL needs LATTICESKIN_BUILD_GLTF (the samples import glTF)")
endif()
if(LATTICESKIN_BUILD_GL)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
    pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
    # The turntable's animated WebP (support/image).
    pkg_check_modules(WEBPMUX REQUIRED IMPORTED_TARGET libwebpmux)
    find_package(glfw3 3.3 CONFIG REQUIRED)
    find_package(OpenGL REQUIRED)
endif()

add_subdirectory(runtime)
add_subdirectory(offline)
add_subdirectory(importers)
add_subdirectory(support)
if(LATTICESKIN_BUILD_GLTF)
    add_subdirectory(tools)
endif()
if(LATTICESKIN_BUILD_GL)
    add_subdirectory(samples)
endif()
if(LATTICESKIN_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()

# The installable package: find_package(latticeskin [COMPONENTS core offline gltf gl]), see
# cmake/latticeskinConfig.cmake.in: latticeskin::core (the GL-free runtime layers),
# latticeskin::offline (builders and bake writing), latticeskin::gltf (importer) and
# latticeskin::gl (renderer), plus one target per layer.
include(CMakePackageConfigHelpers)
latticeskin_install_components(${LATTICESKIN_PACKAGE_COMPONENTS})
set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/latticeskin)
set(LATTICESKIN_SHADER_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/latticeskin/shaders)
configure_package_config_file(cmake/latticeskinConfig.cmake.in
    ${PROJECT_BINARY_DIR}/latticeskinConfig.cmake INSTALL_DESTINATION ${config_dir}
    PATH_VARS LATTICESKIN_SHADER_INSTALL_DIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/latticeskinConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/latticeskinConfig.cmake
    ${PROJECT_BINARY_DIR}/latticeskinConfigVersion.cmake DESTINATION ${config_dir})
