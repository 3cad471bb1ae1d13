// Suite "machine": the denominators other suites compare against, the build's -march and the
// kernel variants this CPU runs, for the record.
#include "bench.h"

namespace latticeskin::bench {

void run_machine_suite(Json& out) {
    out["isa"] = LATTICESKIN_ISA_NAME[0] != '\0' ? LATTICESKIN_ISA_NAME : "compiler default";
    out["kernels"] = kernels();
    out["fma_gflops"] = measure_fma_gflops();
    out["copy_gbps"] = measure_copy_gbps();
}

}  // namespace latticeskin::bench
