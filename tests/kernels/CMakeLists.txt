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

