// The negative control of scripts/test --portable: executes AVX2 and FMA whatever the CPU, so
// on a CPU without them (an emulated one, qemu-x86_64 -cpu Nehalem) it must die of SIGILL.
// That is what shows the emulator would catch an AVX2 instruction in the test programs.
#include <cstdio>

#include <latticeskin/common/cpu.h>

#include <immintrin.h>

namespace {

LATTICESKIN_BEGIN_AVX2_FMA
float multiply_add(float x) {
    float lanes[8];
    const __m256 v = _mm256_set1_ps(x);
    _mm256_storeu_ps(lanes, _mm256_fmadd_ps(v, v, v));
    return lanes[7];
}
LATTICESKIN_END_AVX2_FMA

}  // namespace

int main(int argc, char**) {
    std::printf("avx2-probe: %g (AVX2 and FMA ran)\n", double(multiply_add(float(argc))));
    return 0;
}
