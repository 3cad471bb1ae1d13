// Clip markers from an animation's extras: read, ordered, malformed ones skipped with a warning
// naming them, and written back by the writer.
#include <doctest/doctest.h>

#include <latticeskin/gltf/writer.h>
#include <latticeskin/procedural/creature.h>

#include "raw_gltf.h"

using namespace latticeskin;
using test::RawGltf;

namespace {

// The triangle with a 2 s translation animation on its node.
RawGltf animated_triangle() {
    RawGltf raw = test::triangle();
    const std::vector<float> times = {0, 2};
    const std::vector<float> values = {0, 0, 0, 1, 0, 0};
    raw.animate(raw.accessor(raw.view(times), 5126, 2, "SCALAR", {{"min", {0}}, {"max", {2}}}),
                raw.accessor(raw.view(values), 5126, 2, "VEC3"), 0, "translation");
    return raw;
}

}  // namespace

TEST_CASE("markers: an animation's extras name instants on its clip, ordered by time") {
    RawGltf raw = animated_triangle();
    raw.json["animations"][0]["extras"] = {{"markers",
                                            {{{"time", 1.5}, {"name", "right_foot"}},
                                             {{"time", 0.5}, {"name", "left_foot"}},
                                             {{"time", 2}, {"name", "end"}}}}};
    const test::Imported imported = test::import(raw);
    REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
    CHECK(imported.warnings.empty());
    const latticeskin::Vector<anim::Marker>& markers = imported.model->clips[0].markers;
    REQUIRE(markers.size() == 3);
    CHECK(markers[0].name == "left_foot");
    CHECK(markers[0].time == 0.5f);
    CHECK(markers[1].name == "right_foot");
    CHECK(markers[2].name == "end");
    CHECK(markers[2].time == 2.0f);
}

TEST_CASE("markers: malformed ones are skipped with a warning, the import goes on") {
    RawGltf raw = animated_triangle();
    raw.json["animations"][0]["extras"] = {{"markers",
                                            {{{"time", 0.5}, {"name", "kept"}},
                                             {{"time", 3.0}, {"name", "after the end"}},
                                             {{"time", -1}, {"name", "before the start"}},
                                             {{"name", "no time"}},
                                             {{"time", 1.0}, {"name", 7}},
                                             "not an object"}}};
    const test::Imported imported = test::import(raw);
    REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
    REQUIRE(imported.model->clips[0].markers.size() == 1);
    CHECK(imported.model->clips[0].markers[0].name == "kept");
    REQUIRE(imported.warnings.size() == 5);
    CHECK(imported.warnings[0] ==
          "test.gltf: animations[0].extras.markers[1]: needs a \"time\" within [0, 2] and a "
          "string \"name\"; skipped");
    CHECK(imported.warnings[4].find("markers[5]") != std::string::npos);

    raw.json["animations"][0]["extras"] = {{"markers", "footsteps"}};
    const test::Imported not_array = test::import(raw);
    REQUIRE(not_array.model.ok());
    CHECK(not_array.warnings ==
          std::vector<std::string>{"test.gltf: animations[0].extras.markers is not an array, "
                                   "ignored"});
}

TEST_CASE("markers: the writer stores them where the importer reads them") {
    Result<anim::Model> built = procedural::build_creature(procedural::bending_tube());
    REQUIRE(built.ok());
    built->clips[0].add_marker(1.25f, "b");
    built->clips[0].add_marker(0.0f, "a");
    built->clips[0].add_marker(2.0f, "c");
    REQUIRE(built->validate().ok());
    for (const gltf::Container container : {gltf::Container::glb, gltf::Container::gltf_embedded}) {
        const Result<latticeskin::Vector<std::uint8_t>> bytes =
            gltf::write_model(*built, container);
        REQUIRE(bytes.ok());
        const test::Imported imported =
            test::import_bytes(*bytes, container == gltf::Container::glb ? "t.glb" : "t.gltf");
        REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
        const latticeskin::Vector<anim::Marker>& markers = imported.model->clips[0].markers;
        REQUIRE(markers.size() == 3);
        for (std::size_t m = 0; m < 3; ++m) {
            CHECK(markers[m].name == built->clips[0].markers[m].name);
            CHECK(markers[m].time == built->clips[0].markers[m].time);
        }
    }
}
