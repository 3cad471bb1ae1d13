// Lattice + LTT files: bit-exact round trips and files on disk. Damaged files, one per kind of
// damage, are in the bad-input catalogue (tests/robustness/test_catalogue.cpp).
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <doctest/doctest.h>

#include <latticeskin/lattice/lattice_file.h>
#include <latticeskin/offline/generators.h>

#include "lattice_fixtures.h"

using namespace latticeskin;

namespace {

constexpr std::size_t header_size = 32;

lattice::Lattice sample_lattice() {
    return std::move(offline::make_twisted_lattice({6, 7, 8})).value();
}

}  // namespace

TEST_CASE("saving, loading and saving again is bit-exact, for every generator") {
    for (const test::NamedLattice& entry : test::generator_lattices()) {
        const std::string& name = entry.name;
        const lattice::Lattice& lattice = entry.lattice;
        INFO(name);
        const latticeskin::Vector<std::uint8_t> bytes = lattice::save_lattice(lattice);
        // Version 2 (periodic axes) has one more u32 than version 1.
        const std::size_t fixed = lattice.dims().periodic != 0 ? 60 : 56;
        CHECK(bytes.size() == header_size + fixed + lattice.dims().point_count() * 24 +
                                  std::size_t(lattice.ltt().cube_count()) * 4);
        const Result<lattice::Lattice> loaded = lattice::load_lattice(bytes, name);
        REQUIRE_MESSAGE(loaded.ok(), loaded.status().message());
        CHECK(lattice::save_lattice(*loaded) == bytes);
        CHECK(loaded->dims() == lattice.dims());
        CHECK(std::memcmp(loaded->rest_points().data(), lattice.rest_points().data(),
                          lattice.rest_points().size_bytes()) == 0);
        CHECK(loaded->ltt() == lattice.ltt());
        CHECK(loaded->region_bounds().min == lattice.region_bounds().min);
        CHECK(loaded->region_bounds().max == lattice.region_bounds().max);
    }
}

TEST_CASE("lattice files on disk") {
    const lattice::Lattice lattice = sample_lattice();
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("latticeskin-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::filesystem::path path = dir / "twist.lattice";
    REQUIRE(lattice::save_lattice_file(lattice, path).ok());
    const Result<lattice::Lattice> loaded = lattice::load_lattice_file(path);
    REQUIRE(loaded.ok());
    CHECK(lattice::save_lattice(*loaded) == lattice::save_lattice(lattice));

    const Result<lattice::Lattice> missing = lattice::load_lattice_file(dir / "missing.lattice");
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.status().code() == StatusCode::io_error);
    CHECK(missing.status().message().find((dir / "missing.lattice").string() + ": ") == 0);
    CHECK(lattice::save_lattice_file(lattice, dir / "no-such-dir" / "x.lattice").code() ==
          StatusCode::io_error);
    std::filesystem::remove_all(dir);
}
