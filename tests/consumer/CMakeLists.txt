# A project outside latticeskin's build, as an engine would write it: it finds the installed
# package with the components CONSUMER_COMPONENTS names (comma-separated), links them and plays
# a bake with the runtime (latticeskin::core) alone. Built with -fno-exceptions, as many engines
# are. Each component must pull in only what it needs: the configuration fails if a target of a
# component not asked for, or of a dependency the components do not need, exists after
# find_package.
cmake_minimum_required(VERSION 3.25)
project(latticeskin_consumer LANGUAGES CXX)

set(CONSUMER_COMPONENTS "core" CACHE STRING "latticeskin components to find, comma-separated")
option(CONSUMER_SHARED "The package holds shared libraries" OFF)
string(REPLACE "," ";" components "${CONSUMER_COMPONENTS}")

find_package(latticeskin 0.1 REQUIRED COMPONENTS ${components})

set(unexpected "")
if(NOT "gltf" IN_LIST components)
    list(APPEND unexpected latticeskin::gltf)
endif()
if(NOT "gltf" IN_LIST components OR CONSUMER_SHARED)
    # The importer's own dependencies: a static latticeskin::gltf passes them on to the link,
    # a shared one keeps them to itself.
    list(APPEND unexpected TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json PkgConfig::STB)
endif()
if(NOT "gl" IN_LIST components)
    list(APPEND unexpected latticeskin::gl)
endif()
if(NOT "offline" IN_LIST components)
    list(APPEND unexpected latticeskin::offline)
endif()
foreach(target IN LISTS unexpected)
    if(TARGET ${target})
        message(FATAL_ERROR
            "find_package(latticeskin COMPONENTS ${CONSUMER_COMPONENTS}) defined ${target}")
    endif()
endforeach()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE latticeskin::core)
target_compile_options(consumer PRIVATE -fno-exceptions -Wall -Wextra -Werror)
if("gltf" IN_LIST components)
    target_link_libraries(consumer PRIVATE latticeskin::gltf)
    target_compile_definitions(consumer PRIVATE CONSUMER_GLTF)
endif()
if("gl" IN_LIST components)
    target_link_libraries(consumer PRIVATE latticeskin::gl)
    target_compile_definitions(consumer PRIVATE CONSUMER_GL)
endif()
