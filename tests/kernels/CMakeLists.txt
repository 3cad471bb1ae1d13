# The dispatched kernels against their definitions (latticeskin/common/cpu.h), registered twice:
# kernels.* with the variant this CPU gets, kernels.portable.* with LATTICESKIN_KERNELS=portable,
# so that a CI machine with AVX2 tests both variants.
latticeskin_test(kernels SOURCES test_kernels.cpp
    LIBS latticeskin::anim latticeskin::lattice latticeskin::control)
doctest_discover_tests(test-kernels
    TEST_PREFIX "kernels.portable."
    TEST_SPEC "*"
    TEST_LIST test-kernels_portable_TESTS
    PROPERTIES LABELS kernels SKIP_REGULAR_EXPRESSION "SKIPPED:"
        ENVIRONMENT "LATTICESKIN_KERNELS=portable")

# Not a test: scripts/test --portable expects it to die of SIGILL under an emulated CPU without
# AVX2.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|i.86)$")
    latticeskin_program(avx2-probe SOURCES avx2_probe.cpp LIBS latticeskin::common)
endif()
