// Checks on a character instance's frames that more than one test file makes.
#pragma once

#include <cstdint>
#include <vector>

#include <doctest/doctest.h>
#include <glm/vec3.hpp>

#include "allocation_counter.h"
#include "latticeskin/character/character.h"

namespace latticeskin::test {

// The instance plays its first clip; after one frame, ten more (update, bounds, and the deformed
// positions of the primitive with and without normals, into `vertex_count` caller-owned
// vertices) allocate nothing.
inline void check_frames_allocate_nothing(character::CharacterInstance& instance,
                                          std::uint32_t mesh_instance, std::uint32_t primitive,
                                          std::size_t vertex_count) {
    REQUIRE(instance.animation().animator().play(0).ok());
    std::vector<glm::vec3> positions(vertex_count);
    std::vector<glm::vec3> normals(vertex_count);
    REQUIRE(instance.update(0.016f).ok());
    const long before = allocation_count();
    for (int frame = 0; frame < 10; ++frame) {
        REQUIRE(instance.update(0.016f).ok());
        (void)instance.bounds();
        REQUIRE(instance.deform(mesh_instance, primitive, positions, normals).ok());
        REQUIRE(instance.deform(mesh_instance, primitive, positions).ok());
    }
    CHECK(allocation_count() == before);
}

}  // namespace latticeskin::test
