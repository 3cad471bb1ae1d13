#include "catalogue.h"

#include <doctest/doctest.h>

#include <latticeskin/lattice/lattice_file.h>

#include "peak_memory.h"

namespace latticeskin::test {

namespace {

bool matches(const std::string& message, const std::string& expected) {
    if (expected.size() >= 3 && expected.ends_with("...")) {
        return message.starts_with(expected.substr(0, expected.size() - 3));
    }
    return message == expected;
}

// The loader's verdict: whether it held a value, and its status.
struct Verdict {
    bool has_value;
    Status status;
};

Verdict load(const BadInput& entry) {
    if (entry.loader == Loader::lattice) {
        const Result<lattice::Lattice> lattice = lattice::load_lattice(entry.bytes, entry.file);
        return {lattice.ok(), lattice.status()};
    }
    gltf::ImportOptions options = entry.options;
    const Result<anim::Model> model =
        gltf::import_memory(entry.bytes, entry.file, entry.base_dir, options);
    return {model.ok(), model.status()};
}

}  // namespace

std::size_t check_catalogue(const std::vector<BadInput>& entries) {
    for (const BadInput& entry : entries) {
        INFO(entry.defect);
        std::size_t peak = 0;
        Verdict verdict{false, Status()};
        {
            const PeakMemory memory;
            verdict = load(entry);
            peak = memory.peak();
        }
        CHECK_FALSE(verdict.has_value);
        CHECK(to_string(verdict.status.code()) == std::string(to_string(entry.code)));
        CHECK_MESSAGE(matches(verdict.status.message(), entry.message),
                      "got      " << verdict.status.message() << "\nexpected " << entry.message);
        CHECK_MESSAGE(peak <= max_refusal_bytes, peak << " bytes allocated at once");
    }
    return entries.size();
}

}  // namespace latticeskin::test
