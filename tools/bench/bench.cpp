#include "bench.h"

#include <immintrin.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>

#include <cstdio>

#include "latticeskin/common/cpu.h"

namespace latticeskin::bench {

double median(std::vector<double> values) {
    if (values.empty()) return 0.0;
    const std::size_t mid = values.size() / 2;
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid),
                     values.end());
    return values[mid];
}

double mean(const std::vector<double>& values) {
    double sum = 0.0;
    for (const double v : values)
        sum += v;
    return values.empty() ? 0.0 : sum / double(values.size());
}

namespace {

// Twelve independent accumulators: two FMA ports with a 4-cycle latency need at least eight
// in flight; twelve leave room. Built for AVX2+FMA whatever LATTICESKIN_ISA says, and only
// called when the CPU has them.
__attribute__((target("avx2,fma"))) double fma_loop(long iterations) {
    __m256 acc[12];
    for (int i = 0; i < 12; ++i)
        acc[i] = _mm256_set1_ps(1.0f + 0.001f * static_cast<float>(i));
    const __m256 a = _mm256_set1_ps(0.999999f);
    const __m256 b = _mm256_set1_ps(1e-7f);
    for (long n = 0; n < iterations; ++n) {
        for (int i = 0; i < 12; ++i)
            acc[i] = _mm256_fmadd_ps(acc[i], a, b);
    }
    __m256 sum = acc[0];
    for (int i = 1; i < 12; ++i)
        sum = _mm256_add_ps(sum, acc[i]);
    float lanes[8];
    _mm256_storeu_ps(lanes, sum);
    return lanes[0];
}

}  // namespace

double measure_fma_gflops() {
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return 0.0;
    constexpr long iterations = 20'000'000;
    constexpr double flops = double(iterations) * 12 * 8 * 2;
    double best = 1e30;
    for (int repeat = 0; repeat < 5; ++repeat) {
        const double start = now_seconds();
        do_not_optimize(fma_loop(iterations));
        best = std::min(best, now_seconds() - start);
    }
    return flops / best * 1e-9;
}

double measure_copy_gbps() {
    constexpr std::size_t bytes = std::size_t(256) << 20;
    std::unique_ptr<char[]> from(new char[bytes]);
    std::unique_ptr<char[]> to(new char[bytes]);
    std::memset(from.get(), 1, bytes);
    std::memset(to.get(), 2, bytes);  // touch every page before timing
    double best = 1e30;
    for (int repeat = 0; repeat < 5; ++repeat) {
        const double start = now_seconds();
        std::memcpy(to.get(), from.get(), bytes);
        do_not_optimize(to[bytes / 2]);
        best = std::min(best, now_seconds() - start);
    }
    return double(bytes) / best * 1e-9;
}

Json kernels() {
    const char* variant = to_string(kernel_variant());
    return Json{{"eq1_arrays", variant},
                {"eq1_point", variant},
                {"lbs", variant},
                {"control_point_skinning", variant},
                {"refinement_cell_bounds", variant}};
}

std::optional<std::filesystem::path> shared_dir() {
    std::filesystem::path dir = LATTICESKIN_DEFAULT_SHARED_DIR;
    if (const char* env = std::getenv("LATTICESKIN_SHARED_DIR")) dir = env;
    std::error_code error;
    if (!std::filesystem::is_directory(dir, error)) return std::nullopt;
    return std::filesystem::canonical(dir, error);
}

character::CharacterInstance make_instance(std::shared_ptr<const character::CharacterAsset> asset,
                                           const character::InstanceOptions& options) {
    Result<character::CharacterInstance> instance =
        character::CharacterInstance::create(std::move(asset), options);
    if (!instance) {
        std::fprintf(stderr, "latticeskin-bench: %s\n", instance.status().message().c_str());
        std::exit(1);
    }
    return std::move(instance).value();
}

}  // namespace latticeskin::bench
