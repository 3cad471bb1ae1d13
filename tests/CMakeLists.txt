find_package(doctest CONFIG REQUIRED)
include(doctest)

# Where the fixture builtin_bakes (below) writes the built-in models' bakes (builtin_bake.h).
set(LATTICESKIN_BUILTIN_BAKES "${CMAKE_CURRENT_BINARY_DIR}/builtin-bakes")

# Shared by every test program: doctest's main and the ../shared lookup.
add_library(latticeskin_test_support STATIC support/doctest_main.cpp support/test_support.cpp)
target_include_directories(latticeskin_test_support PUBLIC support)
target_link_libraries(latticeskin_test_support PUBLIC doctest::doctest)
target_compile_definitions(latticeskin_test_support
    PRIVATE LATTICESKIN_DEFAULT_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    PUBLIC LATTICESKIN_BUILTIN_BAKES="${LATTICESKIN_BUILTIN_BAKES}")
latticeskin_compile_defaults(latticeskin_test_support)

# Replaces the global operator new to count allocations: link it only into test programs that
# prove a frame allocates nothing.
add_library(latticeskin_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(latticeskin_allocation_counter PUBLIC support)
latticeskin_compile_defaults(latticeskin_allocation_counter)

# Every test program with the label threading (its name or one of its LABELS), so that
# scripts/test --tsan builds only those.
add_custom_target(threading_tests)

# The built-in models as bakes, made once per ctest run (the fixture builtin_bakes) for the
# tests of programs' options that any model would do: loading a bake takes a fraction of the
# time that building the model does, most of all under the sanitizers.
if(TARGET latticeskin-bake)
    foreach(builtin default tube)
        add_test(NAME "setup.latticeskin-bake --builtin ${builtin}"
            COMMAND latticeskin-bake --builtin ${builtin}
                -o "${LATTICESKIN_BUILTIN_BAKES}/${builtin}.bake")
        set_tests_properties("setup.latticeskin-bake --builtin ${builtin}" PROPERTIES
            FIXTURES_SETUP builtin_bakes LABELS setup
            ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")
    endforeach()
    file(MAKE_DIRECTORY "${LATTICESKIN_BUILTIN_BAKES}")
endif()

# latticeskin_test(<name> SOURCES ... LIBS ... [LABELS ...] [FIXTURES ...]): build/bin/test-<name>,
# one ctest test per doctest case, each requiring the FIXTURES (e.g. builtin_bakes). A case that
# prints "SKIPPED:" (e.g. ../shared missing) shows as skipped.
function(latticeskin_test name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS;FIXTURES" ${ARGN})
    add_executable(test-${name} ${ARG_SOURCES})
    latticeskin_compile_defaults(test-${name})
    target_link_libraries(test-${name} PRIVATE latticeskin_test_support ${ARG_LIBS})
    if(name STREQUAL "threading" OR "threading" IN_LIST ARG_LABELS)
        add_dependencies(threading_tests test-${name})
    endif()
    doctest_discover_tests(test-${name}
        TEST_PREFIX "${name}."
        PROPERTIES LABELS ${name} SKIP_REGULAR_EXPRESSION "SKIPPED:"
        ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")
    # Further labels and the fixtures: a list cannot pass through doctest_discover_tests'
    # PROPERTIES (it would shift the property pairs after it and lose SKIP_REGULAR_EXPRESSION),
    # so a script that ctest reads after the discovered tests sets them.
    if(ARG_LABELS OR ARG_FIXTURES)
        set(labels ${name} ${ARG_LABELS})
        set(script "${CMAKE_CURRENT_BINARY_DIR}/test-${name}_properties.cmake")
        file(WRITE "${script}"
            "if(DEFINED test-${name}_TESTS)\n"
            "  set_tests_properties(\${test-${name}_TESTS} PROPERTIES LABELS \"${labels}\")\n")
        if(ARG_FIXTURES)
            file(APPEND "${script}"
                "  set_tests_properties(\${test-${name}_TESTS} PROPERTIES\n"
                "    FIXTURES_REQUIRED \"${ARG_FIXTURES}\")\n")
        endif()
        file(APPEND "${script}" "endif()\n")
        set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
    endif()
endfunction()

# latticeskin_portable_tests(<name> <doctest test-case filter>): registers those test cases of
# test-<name> once more as <name>.portable.*, with LATTICESKIN_KERNELS=portable, so that a CPU
# with AVX2 tests both variants of the dispatched kernels (latticeskin/common/cpu.h).
function(latticeskin_portable_tests name spec)
    doctest_discover_tests(test-${name}
        TEST_PREFIX "${name}.portable."
        TEST_SPEC "${spec}"
        TEST_LIST test-${name}_portable_TESTS
        PROPERTIES LABELS ${name} SKIP_REGULAR_EXPRESSION "SKIPPED:"
            ENVIRONMENT "LATTICESKIN_KERNELS=portable")
endfunction()

latticeskin_test(common SOURCES common/test_status.cpp LIBS latticeskin::common)

foreach(folder anim lattice refine control kernels)
    add_subdirectory(${folder})
endforeach()
if(LATTICESKIN_BUILD_GLTF)
    foreach(folder character gltf robustness fuzz tools)
        add_subdirectory(${folder})
    endforeach()
endif()
if(LATTICESKIN_BUILD_GL)
    add_subdirectory(gl)
endif()

# The installed package must work for another CMake project (tests/consumer), component by
# component, playing a bake with the runtime alone; consumer-strip makes the bake.
string(REPLACE ";" "," consumer_components "${LATTICESKIN_PACKAGE_COMPONENTS}")
latticeskin_program(consumer-strip SOURCES consumer/write_strip.cpp LIBS latticeskin::offline)
set(consumer_test "consumer: find_package(latticeskin) from an installed tree plays a bake")
add_test(NAME ${consumer_test}
    COMMAND ${CMAKE_COMMAND}
        -DBUILD_DIR=${PROJECT_BINARY_DIR}
        -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
        -DGENERATOR=${CMAKE_GENERATOR}
        -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
        -DCOMPONENTS=${consumer_components}
        -DSHARED=${BUILD_SHARED_LIBS}
        -DSOVERSION=${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
        -DCMAKE_LIBRARY_ARCHITECTURE=${CMAKE_LIBRARY_ARCHITECTURE}
        -DSANITIZE=${LATTICESKIN_SANITIZE}
        -DSTRIP_BAKER=$<TARGET_FILE:consumer-strip>
        -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(${consumer_test} PROPERTIES LABELS consumer RUN_SERIAL TRUE)
