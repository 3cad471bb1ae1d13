# Fuzz targets. A target <name> is two files and one line below: fuzz_<name>.cpp (its
# LLVMFuzzerTestOneInput) and seeds_<name>.cpp (the program writing its seed corpus).
# Every build gets seeds-<name> and replay-<name> (the target run on files) and the ctest tests
# fuzz.<name>.seeds (writes the corpus), fuzz.<name>.replay (runs the target on it) and, when
# regressions/<name>/ exists, fuzz.<name>.regressions (every input a fuzzer crashed on), all
# labelled fuzz. With -DLATTICESKIN_FUZZ=ON (clang; scripts/fuzz) fuzz-<name> is the libFuzzer
# program, and build-fuzz/fuzz_targets.txt lists the names for scripts/fuzz.
add_library(latticeskin_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(latticeskin_fuzz_support
    PUBLIC latticeskin::gltf latticeskin::offline latticeskin::procedural)
latticeskin_compile_defaults(latticeskin_fuzz_support)

add_library(latticeskin_seed_support STATIC seed_support.cpp)
target_link_libraries(latticeskin_seed_support
    PUBLIC latticeskin::gltf latticeskin::offline PRIVATE latticeskin_test_gltf)
latticeskin_compile_defaults(latticeskin_seed_support)

set(fuzz_target_list ${PROJECT_BINARY_DIR}/fuzz_targets.txt)
if(LATTICESKIN_FUZZ)
    add_custom_target(fuzz_targets)
    file(WRITE ${fuzz_target_list} "")
endif()

function(latticeskin_fuzz_target name)
    cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
    latticeskin_program(seeds-${name} SOURCES seeds_${name}.cpp
        LIBS latticeskin_seed_support ${ARG_LIBS})
    latticeskin_program(replay-${name} SOURCES fuzz_${name}.cpp replay_main.cpp
        LIBS latticeskin_fuzz_support ${ARG_LIBS})

    set(seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds/${name})
    add_test(NAME fuzz.${name}.seeds
        COMMAND seeds-${name} ${seeds} ${PROJECT_SOURCE_DIR}/../shared)
    set_tests_properties(fuzz.${name}.seeds PROPERTIES
        FIXTURES_SETUP fuzz_seeds_${name} LABELS fuzz)
    add_test(NAME fuzz.${name}.replay COMMAND replay-${name} ${seeds})
    set_tests_properties(fuzz.${name}.replay PROPERTIES
        FIXTURES_REQUIRED fuzz_seeds_${name} LABELS fuzz)
    set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    if(EXISTS ${regressions})
        add_test(NAME fuzz.${name}.regressions COMMAND replay-${name} ${regressions})
        set_tests_properties(fuzz.${name}.regressions PROPERTIES LABELS fuzz)
    endif()

    if(LATTICESKIN_FUZZ)
        latticeskin_program(fuzz-${name} SOURCES fuzz_${name}.cpp
            LIBS latticeskin_fuzz_support ${ARG_LIBS})
        target_link_options(fuzz-${name} PRIVATE -fsanitize=fuzzer)
        add_dependencies(fuzz_targets fuzz-${name} seeds-${name})
        file(APPEND ${fuzz_target_list} "${name}\n")
    endif()
endfunction()

latticeskin_fuzz_target(gltf)
latticeskin_fuzz_target(glb)
latticeskin_fuzz_target(lattice)
# Its seeds are bakes of fuzz::bake_model(), which lives with the fuzz support.
latticeskin_fuzz_target(bake LIBS latticeskin_fuzz_support)
# A character's API driven by random call sequences (property fuzzing).
latticeskin_fuzz_target(instance)
