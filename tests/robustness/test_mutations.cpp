// Damaged files never crash the importer or slip through unchecked: thousands of mutations of
// a valid file (numbers in its JSON replaced by hostile values, bytes of its GLB flipped or
// cut) must each import to a valid model or to an error. Meant for the sanitizer build.
#include <doctest/doctest.h>

#include <random>

#include <latticeskin/gltf/writer.h>

#include "models.h"
#include "raw_gltf.h"

using namespace latticeskin;

namespace {

// Every number in the document, as a JSON pointer.
void numbers(const nlohmann::json& value, const nlohmann::json::json_pointer& at,
             latticeskin::Vector<nlohmann::json::json_pointer>& out) {
    if (value.is_number()) {
        out.push_back(at);
    } else if (value.is_array()) {
        for (std::size_t i = 0; i < value.size(); ++i)
            numbers(value[i], at / i, out);
    } else if (value.is_object()) {
        for (const auto& [key, child] : value.items())
            numbers(child, at / key, out);
    }
}

void check_imports_or_refuses(const latticeskin::Vector<std::uint8_t>& bytes) {
    const test::Imported imported = test::import_bytes(bytes, "mutant");
    if (imported.model.ok()) {
        CHECK(imported.model->validate().ok());
    } else {
        CHECK(imported.model.status().message().starts_with("mutant: "));
    }
}

}  // namespace

TEST_CASE("JSON numbers replaced by hostile values are refused or imported, never crash") {
    const Result<latticeskin::Vector<std::uint8_t>> written =
        gltf::write_model(test::everything_model(), gltf::Container::gltf_embedded);
    REQUIRE(written.ok());
    const nlohmann::json original = nlohmann::json::parse(written->begin(), written->end());
    latticeskin::Vector<nlohmann::json::json_pointer> pointers;
    numbers(original, nlohmann::json::json_pointer(), pointers);
    REQUIRE(pointers.size() > 100);
    const nlohmann::json hostile[] = {
        -1,         0,           1,           2,    3,    4,   7,    255,  256,  65535, 65536,
        2147483647, 4294967295u, -2147483648, 1e30, -0.5, 0.5, 5120, 5124, 5126, 5130};
    std::mt19937 random(2024);
    for (int trial = 0; trial < 1500; ++trial) {
        nlohmann::json mutant = original;
        const int changes = 1 + int(random() % 3);
        for (int c = 0; c < changes; ++c) {
            mutant[pointers[random() % pointers.size()]] = hostile[random() % std::size(hostile)];
        }
        const std::string text = mutant.dump();
        check_imports_or_refuses({text.begin(), text.end()});
    }
}

TEST_CASE("GLB bytes flipped or cut are refused or imported, never crash") {
    const Result<latticeskin::Vector<std::uint8_t>> written =
        gltf::write_model(test::everything_model(), gltf::Container::glb);
    REQUIRE(written.ok());
    std::mt19937 random(7);
    for (int trial = 0; trial < 1500; ++trial) {
        latticeskin::Vector<std::uint8_t> mutant = *written;
        if (trial % 5 == 0) {
            mutant.resize(random() % mutant.size());
        } else {
            const int flips = 1 + int(random() % 8);
            for (int f = 0; f < flips; ++f)
                mutant[random() % mutant.size()] = std::uint8_t(random());
        }
        check_imports_or_refuses(mutant);
    }
}
