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

# latticeskin_library(<name> [GL_FREE] SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates latticeskin_<name>, exported and aliased as latticeskin::<name>, with its public
# headers under include/latticeskin/<...>. GL_FREE layers are built with -fno-exceptions, which
# proves that they never throw and that an engine built that way can embed them.
function(latticeskin_library name)
    cmake_parse_arguments(ARG "GL_FREE" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
    set(target latticeskin_${name})
    add_library(${target} ${ARG_SOURCES})
    add_library(latticeskin::${name} ALIAS ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
    target_include_directories(${target} PUBLIC
        $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    latticeskin_compile_defaults(${target})
    if(ARG_GL_FREE)
        target_compile_options(${target} PRIVATE -fno-exceptions)
    endif()
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    set_property(GLOBAL APPEND PROPERTY LATTICESKIN_INSTALL_TARGETS ${target})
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
