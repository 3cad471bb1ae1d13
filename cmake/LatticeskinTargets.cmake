# Helpers that give every latticeskin target the same build rules.
include(GNUInstallDirs)

# Our own code: warnings are errors with GCC 12 and Clang 14. Third-party headers come in
# through imported targets, whose include folders CMake marks as system headers.
function(latticeskin_compile_defaults target)
    target_compile_features(${target} PUBLIC cxx_std_20)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
    if(LATTICESKIN_ISA)
        target_compile_options(${target} PRIVATE -march=${LATTICESKIN_ISA})
    endif()
endfunction()

# latticeskin_library(<name> [GL_FREE] [COMPONENT <component>] SOURCES ... [PUBLIC_DEPS ...]
#                     [PRIVATE_DEPS ...])
# Creates latticeskin_<name>, aliased as latticeskin::<name> and installed in the package
# component <component> (core unless given; see latticeskinConfig.cmake.in), with its public headers
# under include/latticeskin/<...>. Static, or shared with BUILD_SHARED_LIBS (SOVERSION
# major.minor: 0.x versions break the ABI at each minor version). GL_FREE layers are built with
# -fno-exceptions, which proves that they never throw and that an engine built that way can
# embed them, and with -fno-math-errno: they never read errno, and a square root that may set
# it is a call the compiler will not vectorise.
function(latticeskin_library name)
    cmake_parse_arguments(ARG "GL_FREE" "COMPONENT" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
    if(NOT ARG_COMPONENT)
        set(ARG_COMPONENT core)
    endif()
    set(target latticeskin_${name})
    add_library(${target} ${ARG_SOURCES})
    add_library(latticeskin::${name} ALIAS ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON
        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
        INSTALL_RPATH "$ORIGIN")
    target_include_directories(${target} PUBLIC
        $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    latticeskin_compile_defaults(${target})
    if(ARG_GL_FREE)
        target_compile_options(${target} PRIVATE -fno-exceptions -fno-math-errno)
    endif()
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    set_property(GLOBAL APPEND PROPERTY LATTICESKIN_COMPONENT_${ARG_COMPONENT}_TARGETS ${target})
endfunction()

# latticeskin_install_components(<component>...): installs each component's targets as
# <libdir>/cmake/latticeskin/latticeskin-<component>-targets.cmake, which
# latticeskinConfig.cmake loads for find_package(latticeskin COMPONENTS ...).
function(latticeskin_install_components)
    foreach(component ${ARGN})
        get_property(targets GLOBAL PROPERTY LATTICESKIN_COMPONENT_${component}_TARGETS)
        install(TARGETS ${targets} EXPORT latticeskin-${component}-targets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
            INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
        install(EXPORT latticeskin-${component}-targets NAMESPACE latticeskin::
            DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/latticeskin)
    endforeach()
endfunction()

# latticeskin_program(<name> SOURCES ... [LIBS ...]): an executable in build/bin/.
function(latticeskin_program name)
    cmake_parse_arguments(ARG "INSTALL" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    latticeskin_compile_defaults(${name})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS})
    if(ARG_INSTALL)
        install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    endif()
endfunction()
