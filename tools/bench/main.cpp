// latticeskin-bench [--list] [--suite NAME]... [--json] [--help]
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench.h"
#include "latticeskin/cli/cli.h"

namespace latticeskin::bench {

void run_machine_suite(Json& out);
void run_effd_suite(Json& out);
void run_refine_suite(Json& out);
#ifdef LATTICESKIN_BENCH_GPU
void run_gpu_suite(Json& out);
#else
void run_gpu_suite(Json& out) {
    out["skipped"] = "built with LATTICESKIN_BUILD_GL=OFF";
}
#endif
void run_anim_suite(Json& out);
void run_control_suite(Json& out);
void run_skin_suite(Json& out);
void run_bake_suite(Json& out);
void run_crowd_suite(Json& out);

const std::vector<Suite>& suites() {
    static const std::vector<Suite> all = {
        {"machine", "FMA peak, copy bandwidth and ISA of this machine", run_machine_suite},
        {"effd", "EFFD embedding (LTT vs every cell), array evaluation vs FMA peak",
         run_effd_suite},
        {"refine", "adaptive refinement vs uniform subdivision of a bent tube; Table 1 counts",
         run_refine_suite},
        {"anim", "clip sampling, local-to-model and CPU linear blend skinning", run_anim_suite},
        {"control", "RBF update, DMFFD solve vs cached solve, mass-spring step", run_control_suite},
        {"skin", "skeletal lattice: CPU cost per frame vs CPU skinning, fidelity on shared models",
         run_skin_suite},
        {"bake",
         "bake size and load time vs importing and building, default asset and shared models",
         run_bake_suite},
        {"crowd",
         "100 characters seen by a moving camera: refinement per instance vs none, CPU "
         "skinning, heap, lag",
         run_crowd_suite},
        {"gpu", "FFD vertex shader paths vs linear blend skinning, 100k vertices, offscreen GL",
         run_gpu_suite},
    };
    return all;
}

}  // namespace latticeskin::bench

namespace {

void print_text(const std::string& prefix, const latticeskin::bench::Json& value) {
    if (value.is_object()) {
        for (const auto& [key, child] : value.items())
            print_text(prefix + "." + key, child);
    } else {
        std::printf("%-48s %s\n", prefix.c_str(), value.dump().c_str());
    }
}

constexpr const char* kUsage =
    "usage: latticeskin-bench [--list] [--suite NAME]... [--json]\n"
    "Runs the named suites (all without --suite; --list names them) and prints their figures,\n"
    "one JSON object per suite with --json. Every figure is measured in this process, most as\n"
    "ratios against a baseline measured beside it.\n" LATTICESKIN_CLI_EXIT_STATUS_HELP;

int usage(const std::string& error) {
    return latticeskin::cli::usage_error("latticeskin-bench", error, kUsage);
}

}  // namespace

int main(int argc, char** argv) {
    using namespace latticeskin::bench;
    bool json = false;
    std::vector<const Suite*> selected;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (latticeskin::cli::is_help(arg)) {
            std::printf("%s", kUsage);
            return 0;
        } else if (arg == "--json") {
            json = true;
        } else if (arg == "--list") {
            for (const Suite& suite : suites())
                std::printf("%-10s %s\n", suite.name, suite.summary);
            return 0;
        } else if (arg == "--suite") {
            if (i + 1 == argc) return usage("--suite needs a name");
            const std::string name = argv[++i];
            const Suite* found = nullptr;
            for (const Suite& suite : suites()) {
                if (name == suite.name) found = &suite;
            }
            if (found == nullptr) return usage("unknown suite '" + name + "' (see --list)");
            selected.push_back(found);
        } else {
            return usage("unknown argument '" + arg + "'");
        }
    }
    if (selected.empty()) {
        for (const Suite& suite : suites())
            selected.push_back(&suite);
    }

    Json report = Json::object();
    for (const Suite* suite : selected) {
        std::fprintf(stderr, "running suite %s...\n", suite->name);
        Json out = Json::object();
        suite->run(out);
        if (!json) print_text(suite->name, out);
        report[suite->name] = std::move(out);
    }
    if (json) std::printf("%s\n", report.dump(2).c_str());
    return 0;
}
