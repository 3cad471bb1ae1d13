# The dispatched kernels against their definitions (latticeskin/common/cpu.h), registered twice:
# kernels.* with the variant this CPU gets, kernels.portable.* with LATTICESKIN_KERNELS=portable,
# so that a CI machine with AVX2 tests both variants.
latticeskin_test(kernels SOURCES test_kernels.cpp
    LIBS latticeskin::anim latticeskin::lattice latticeskin::control)
latticeskin_portable_tests(kernels "*")

# Not a test: scripts/test --portable expects it to die of SIGILL under an emulated CPU without
# AVX2.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|i.86)$")
    latticeskin_program(avx2-probe SOURCES avx2_probe.cpp LIBS latticeskin::common)
endif()
