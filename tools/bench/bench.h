// latticeskin-bench: every performance figure the project reports comes from here, as a ratio
// against a baseline measured in the same process (these machines are too noisy for absolute
// thresholds). Each suite fills one flat JSON object; see README "Benchmarks".
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latticeskin/character/character.h"

namespace latticeskin::bench {

using Json = nlohmann::ordered_json;

struct Suite {
    const char* name;
    const char* summary;
    void (*run)(Json& out);  // fills out; a suite that cannot run sets out["skipped"]
};

// The registered suites, in the order they run by default.
const std::vector<Suite>& suites();

// An instance of an asset a suite has built or loaded. Failing here is a library bug, not a
// result: the message is printed and the benchmark exits with status 1.
character::CharacterInstance make_instance(std::shared_ptr<const character::CharacterAsset> asset,
                                           const character::InstanceOptions& options = {});

inline double now_seconds() {
    using clock = std::chrono::steady_clock;
    return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

// Keeps the optimiser from deleting a computation whose result is otherwise unused.
template <class T>
inline void do_not_optimize(const T& value) {
    asm volatile("" : : "r,m"(value) : "memory");
}

double median(std::vector<double> values);
// The arithmetic mean (0 for none): for a per-frame cost whose frames differ by design, as a
// sweep that looks at one slab per update.
double mean(const std::vector<double>& values);

// Median wall time of `repeats` calls of fn(), in seconds.
template <class F>
double median_seconds(int repeats, F&& fn) {
    std::vector<double> times;
    times.reserve(static_cast<std::size_t>(repeats));
    for (int i = 0; i < repeats; ++i) {
        const double start = now_seconds();
        fn();
        times.push_back(now_seconds() - start);
    }
    return median(times);
}

// Single-thread AVX2 FMA peak in GFLOP/s (2 flops per lane per FMA). Suites that report a
// fraction of peak call this themselves, so numerator and denominator share one process.
double measure_fma_gflops();

// Copy bandwidth of a buffer far larger than the caches, in GB/s of bytes copied.
double measure_copy_gbps();

// Which variant each run-time dispatched kernel of the library runs in this process
// (latticeskin/common/cpu.h), stored by each suite that times one under "kernels".
Json kernels();

// ../shared next to the source tree (or $LATTICESKIN_SHARED_DIR), if it exists.
std::optional<std::filesystem::path> shared_dir();

}  // namespace latticeskin::bench
