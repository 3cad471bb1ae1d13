// The built-in models as bakes, for the tests of programs' options that any model would do:
// loading a bake takes a fraction of the time that building the model does, most of all under
// the sanitizers.
#pragma once

#include <filesystem>
#include <string>

#include <doctest/doctest.h>

namespace latticeskin::test {

// The bake of the built-in model `name` ("default", "tube"), made once per ctest run by the
// fixture builtin_bakes (tests/CMakeLists.txt). Fails the test case, saying so, where it is
// missing (a test program run outside ctest).
inline std::string builtin_bake(const char* name) {
    const std::filesystem::path bake =
        std::filesystem::path(LATTICESKIN_BUILTIN_BAKES) / (std::string(name) + ".bake");
    REQUIRE_MESSAGE(std::filesystem::exists(bake),
                    bake.string() << " is missing: the ctest fixture builtin_bakes makes it (run "
                                     "the test through ctest, or latticeskin-bake --builtin "
                                  << name << " -o " << bake.string() << ")");
    return bake.string();
}

}  // namespace latticeskin::test
