// Procedural triangle meshes with per-corner normals and UVs, for the refine tests and the
// bench. Closed shapes are closed after welding: corners on a UV seam or a hard edge repeat
// their position bit for bit (positions are computed from integer grid coordinates, with the
// seam column reusing the first column's values).
#pragma once

#include <cstdint>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <latticeskin/lattice/lattice.h>
#include <latticeskin/refine/refine_mesh.h>
#include "latticeskin/common/memory.h"

namespace latticeskin::scenarios {

struct TriangleMesh {
    Vector<glm::vec3> positions;
    Vector<glm::vec3> normals;
    Vector<glm::vec2> uvs;
    Vector<std::uint32_t> indices;

    std::uint32_t triangle_count() const { return static_cast<std::uint32_t>(indices.size() / 3); }
    lattice::Aabb bounds() const;
    // The mesh as RefineMesh input (the corners are embedded by offline::build_refine_mesh).
    refine::RefineMeshInput input() const;
    void append(const TriangleMesh& other);
};

// An axis-aligned box, each face a grid of segments (per axis) with its own normal and UVs in
// [0,1]^2 (24 corners when segments = 1): hard edges and UV seams on every edge.
TriangleMesh make_box(const glm::dvec3& min, const glm::dvec3& max,
                      const glm::uvec3& segments = {1, 1, 1});

// A UV sphere about the origin, poles on z: `segments` around, `rings` from pole to pole
// (2 * segments * (rings - 1) triangles), smooth normals, a UV seam at angle 0 and pole fans.
TriangleMesh make_uv_sphere(double radius, std::uint32_t segments, std::uint32_t rings);

// A torus about the z axis: `segments` around the axis, `sides` around the tube
// (2 * segments * sides triangles), with UV seams in both directions.
TriangleMesh make_torus(double major_radius, double minor_radius, std::uint32_t segments,
                        std::uint32_t sides);

// An open tube along y, centred on the origin: `around` x `along` quads (2 * around * along
// triangles), smooth normals, a UV seam at angle 0.
TriangleMesh make_tube(double radius, double length, std::uint32_t around, std::uint32_t along);

// A bookcase of nine boxes (two sides, top, bottom, back, four shelves): 108 triangles, about
// 1 x 2 x 0.35 with its lower front corner at the origin.
TriangleMesh make_bookcase();

}  // namespace latticeskin::scenarios
