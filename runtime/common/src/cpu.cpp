#include "latticeskin/common/cpu.h"

#include <cstdlib>
#include <cstring>

namespace latticeskin {

const char* to_string(KernelVariant variant) {
    switch (variant) {
        case KernelVariant::portable: return "portable";
        case KernelVariant::avx2_fma: return "avx2_fma";
    }
    return "unknown";
}

namespace detail {

KernelVariant detect_kernel_variant() {
    const char* forced = std::getenv("LATTICESKIN_KERNELS");
    if (forced != nullptr && std::strcmp(forced, "portable") == 0) return KernelVariant::portable;
#if LATTICESKIN_X86_KERNELS
    // The compiler's CPUID reading (libgcc, or compiler-rt with clang) reports AVX2 only when
    // XGETBV says the OS saves the YMM state. Initialised here too, in case a static
    // constructor of another library asks before the runtime's own constructor has run.
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
        return KernelVariant::avx2_fma;
#endif
    return KernelVariant::portable;
}

}  // namespace detail

}  // namespace latticeskin
