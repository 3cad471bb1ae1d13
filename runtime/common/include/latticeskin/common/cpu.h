// Run-time dispatch of the hot kernels. The default build targets every CPU of its architecture
// (plain x86-64: SSE2); the kernels that dominate a frame also carry an AVX2+FMA variant, and
// each call picks one by kernel_variant(). The dispatched kernels are Eq. 1 over arrays
// (lattice::FfdDeformJob) and per point (lattice::evaluate_ffd and its Jacobian), linear blend
// skinning (anim::SkinningJob::run), control-point skinning (control::ControlPointSkinningJob)
// and the refinement's cell bounds (refine/src/cell_bounds.cpp).
//
// Writing a dispatched kernel (x86 only: inside #if LATTICESKIN_X86_KERNELS):
//   - code written for AVX2 (intrinsics): between LATTICESKIN_BEGIN_AVX2_FMA and
//     LATTICESKIN_END_AVX2_FMA. Code shared by both variants but built on different primitives
//     (deform.cpp's eight-lane type) goes in a file included twice, once outside the region and
//     once inside, each time in its own namespace (lattice/src/deform_kernel.inl);
//   - generic C++ (glm, templates) compiled once more for AVX2+FMA: a wrapper marked
//     LATTICESKIN_AVX2_FMA_CLONE that calls it; everything it calls is inlined into it and
//     compiled for AVX2+FMA (the compiler contracts a*b+c into FMAs), while the generic code
//     itself stays compiled for the build's target (lattice/src/evaluate.cpp). What the wrapper
//     calls must be inline (or a template, or internal): GCC does not inline an out-of-line
//     function of a -fPIC build, which the linker could replace;
//   - the public function calls the AVX2 variant when kernel_variant() is avx2_fma, the portable
//     one otherwise.
// No function compiled for AVX2 can then stand in for a portable one: only the functions
// defined in the region or marked are, never the inline functions of headers they call (unlike
// a whole translation unit compiled with -mavx2, whose inline functions the linker may pick for
// every caller). Give the AVX2 functions or their namespace a name with avx2 in it:
// scripts/test --portable checks that no other function of the libraries holds AVX code.
#pragma once

#include <cstdint>

namespace latticeskin {

enum class KernelVariant : std::uint8_t {
    portable,  // generic code compiled for the build's target (-march, LATTICESKIN_ISA)
    avx2_fma,  // 256-bit AVX2 with FMA
};

// "portable" or "avx2_fma".
const char* to_string(KernelVariant variant);

namespace detail {
KernelVariant detect_kernel_variant();
}  // namespace detail

// The variant every dispatched kernel runs in this process: avx2_fma when the CPU has AVX2 and
// FMA and the operating system saves the 256-bit registers, unless the environment variable
// LATTICESKIN_KERNELS is "portable" (to test or compare the portable variant on such a CPU);
// portable otherwise, and always on other architectures. Decided once, at the first call, and
// never changed afterwards; thread-safe, no allocation.
inline KernelVariant kernel_variant() {
    static const KernelVariant variant = detail::detect_kernel_variant();
    return variant;
}

}  // namespace latticeskin

#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__)
#define LATTICESKIN_X86_KERNELS 1
// Every function defined between the two (templates included) is compiled for AVX2+FMA,
// whatever the build's target; call them only when kernel_variant() is avx2_fma. Include no
// header in between: its inline functions would be compiled for AVX2 too.
#if defined(__clang__)
#define LATTICESKIN_BEGIN_AVX2_FMA \
    _Pragma("clang attribute push(__attribute__((target(\"avx2,fma\"))), apply_to = function)")
#define LATTICESKIN_END_AVX2_FMA _Pragma("clang attribute pop")
#else
#define LATTICESKIN_BEGIN_AVX2_FMA _Pragma("GCC push_options") _Pragma("GCC target(\"avx2,fma\")")
#define LATTICESKIN_END_AVX2_FMA _Pragma("GCC pop_options")
#endif
// On a function: compiled for AVX2+FMA, with every call in it inlined into it (recursively), so
// that the generic code it calls is compiled for AVX2+FMA too.
#define LATTICESKIN_AVX2_FMA_CLONE __attribute__((target("avx2,fma"), flatten))
#else
#define LATTICESKIN_X86_KERNELS 0
#endif
