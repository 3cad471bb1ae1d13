// Clear errors: shaders that do not build, invalid uploads and draws that cannot work.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>

#include <latticeskin/gl/lattice_mesh.h>
#include <latticeskin/gl/program.h>

#include "gl_test_support.h"

using namespace latticeskin;
using namespace latticeskin::test;

namespace {

bool contains(const std::string& text, const char* part) {
    return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("a shader that does not compile reports the GL compile log and the piece names") {
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    const gl::ShaderSource vertex[] = {
        {"header", "#version 330 core\n"},
        {"broken.vert", "void main() { gl_Position = undeclared_thing; }\n"}};
    gl::ProgramSources sources;
    sources.vertex = vertex;
    Result<gl::ShaderProgram> program =
        gl::ShaderProgram::build(f.renderer.gl(), "broken", sources);
    REQUIRE_FALSE(program.ok());
    const std::string& message = program.status().message();
    MESSAGE(message);
    CHECK(contains(message, "program 'broken': vertex shader does not compile"));
    CHECK(contains(message, "undeclared_thing"));  // llvmpipe's log names the identifier
    CHECK(contains(message, "1 = broken.vert"));
}

TEST_CASE("a program that does not link reports the GL link log") {
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    // The vertex shader calls a function that is declared but defined nowhere.
    const gl::ShaderSource vertex[] = {
        {"v",
         "#version 330 core\nvec4 v_missing();\nvoid main() { gl_Position = v_missing(); }\n"}};
    gl::ProgramSources sources;
    sources.vertex = vertex;
    Result<gl::ShaderProgram> program =
        gl::ShaderProgram::build(f.renderer.gl(), "unlinked", sources);
    REQUIRE_FALSE(program.ok());
    MESSAGE(program.status().message());
    CHECK(contains(program.status().message(), "program 'unlinked' does not link"));
    CHECK(contains(program.status().message(), "v_missing"));
}

TEST_CASE("invalid vertex and index data are refused, naming the element") {
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    const gl::LatticeShape shape{5, 5, 5};  // 8 cells
    gl::MeshLayout layout;
    layout.lattice = shape;
    layout.joint_count = 3;
    layout.blend = true;
    Result<gl::MeshBuffers> mesh = f.renderer.create_mesh(layout);
    REQUIRE(mesh.ok());
    std::vector<glm::vec3> positions(4, glm::vec3(0.5f)), normals(4, glm::vec3(0, 0, 1)),
        stu(4, glm::vec3(0.5f));
    std::vector<std::uint32_t> cells = {0, 1, 7, gl::kOutsideLattice};
    std::vector<glm::u16vec4> joints(4, glm::u16vec4(0, 1, 2, 0));
    std::vector<glm::vec4> weights(4, glm::vec4(0.25f));
    std::vector<float> blend(4, 0.5f);
    gl::VertexStreams s;
    s.positions = positions;
    s.normals = normals;
    s.cells = cells;
    s.stu = stu;
    s.lattice_normals = normals;
    s.joints = joints;
    s.weights = weights;
    s.blend = blend;
    const gl::VertexRange all{0, 4};
    REQUIRE(mesh->upload_vertices(s, std::span(&all, 1)).ok());

    const auto refused = [&](const char* expected) {
        const Status status = mesh->upload_vertices(s, std::span(&all, 1));
        CHECK_FALSE(status.ok());
        CHECK_MESSAGE(contains(status.message(), expected), status.message());
    };
    positions[2].y = std::numeric_limits<float>::quiet_NaN();
    refused("vertex 2: position is not finite");
    positions[2].y = 0.5f;
    cells[1] = 8;
    refused("vertex 1: cell 8 is outside the lattice's 8 cells");
    cells[1] = 1;
    stu[0].z = 1.01f;
    refused("vertex 0: (s,t,u) = (0.5, 0.5, 1.01) is outside [0,1]^3");
    stu[0].z = 0.5f;
    joints[3].w = 3;
    refused("vertex 3: joint 3 is beyond the skin's 3 joints");
    joints[3].w = 0;
    blend[1] = -0.1f;
    refused("vertex 1: blend is not in [0,1]");
    blend[1] = 0.5f;
    s.uvs = std::span<const glm::vec2>();
    s.stu = std::span(stu).first(3);
    refused("stream stu has 3 elements, the mesh's layout needs 4");
    s.stu = stu;
    const gl::VertexRange beyond{2, 3};
    CHECK_FALSE(mesh->upload_vertices(s, std::span(&beyond, 1)).ok());

    const std::vector<std::uint32_t> indices = {0, 1, 4};
    const gl::IndexRange triangle{0, 3};
    const Status index_status = mesh->upload_indices(indices, std::span(&triangle, 1));
    CHECK(contains(index_status.message(), "index 2 is vertex 4, beyond the 4 vertices"));
    const gl::IndexRange partial{0, 2};
    CHECK(
        contains(mesh->set_draw_ranges(gl::Deformation::lattice, std::span(&partial, 1)).message(),
                 "not whole triangles"));
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}

TEST_CASE("draws and readbacks that cannot work say why") {
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    const gl::LatticeShape shape{5, 5, 5};
    gl::MeshLayout layout;
    layout.lattice = shape;
    Result<gl::MeshBuffers> mesh = f.renderer.create_mesh(layout);
    REQUIRE(mesh.ok());
    std::vector<glm::vec3> points(3, glm::vec3(0.5f)), normals(3, glm::vec3(0, 0, 1));
    std::vector<std::uint32_t> cells = {0, 1, 2};
    gl::VertexStreams s;
    s.positions = points;
    s.normals = normals;
    s.cells = cells;
    s.stu = points;
    s.lattice_normals = normals;
    const gl::VertexRange all{0, 3};
    REQUIRE(mesh->upload_vertices(s, std::span(&all, 1)).ok());
    const std::vector<std::uint32_t> indices = {0, 1, 2};
    const gl::IndexRange triangle{0, 3};
    REQUIRE(mesh->upload_indices(indices, std::span(&triangle, 1)).ok());
    std::vector<glm::vec3> out(3);

    CHECK(contains(
        f.renderer.deform_vertices(*mesh, nullptr, gl::Deformation::lattice, all, out).message(),
        "lattice vertices need a DeformerBuffers"));
    CHECK(contains(
        f.renderer.deform_vertices(*mesh, nullptr, gl::Deformation::direct, all, out).message(),
        "the mesh's layout has no joints"));
    Result<gl::DeformerBuffers> other = f.renderer.create_deformer({6, 5, 5}, 0);
    REQUIRE(other.ok());
    CHECK(contains(
        f.renderer.deform_vertices(*mesh, &*other, gl::Deformation::lattice, all, out).message(),
        "the deformer's 6x5x5 lattice is not the mesh's 5x5x5"));
    Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(shape, 0);
    REQUIRE(deformer.ok());
    CHECK(contains(
        f.renderer.deform_vertices(*mesh, &*deformer, gl::Deformation::lattice, all, out).message(),
        "set_control_points was never called"));
    CHECK(contains(deformer->set_control_points(points).message(),
                   "3 control points for a 5x5x5 lattice"));
    std::vector<glm::vec3> control_points(shape.control_point_count(), glm::vec3(0.0f));
    control_points[17].x = std::numeric_limits<float>::infinity();
    CHECK(contains(deformer->set_control_points(control_points).message(),
                   "control point 17 is not finite"));
    control_points[17].x = 0.0f;
    REQUIRE(deformer->set_control_points(control_points).ok());
    std::vector<glm::vec3> two(2);
    CHECK(contains(
        f.renderer.deform_vertices(*mesh, &*deformer, gl::Deformation::lattice, {2, 2}, two)
            .message(),
        "vertices [2, +2) of 3"));
    const gl::IndexRange beyond{3, 3};
    REQUIRE(mesh->set_draw_ranges(gl::Deformation::lattice, std::span(&beyond, 1)).ok());
    CHECK(contains(f.renderer.draw(*mesh, &*deformer, gl::Camera{}).message(),
                   "lattice range [3, +3) exceeds the 3 indices"));
    CHECK(contains(f.renderer.create_deformer({3, 5, 5}, 0).status().message(),
                   "each axis needs 4..1024"));
    CHECK(contains(f.renderer.create_deformer(shape, 100000).status().message(),
                   "the joint block holds"));
    gl::MeshLayout too_many_joints;
    too_many_joints.joint_count = f.renderer.joint_capacity() + 1;
    CHECK(contains(f.renderer.create_mesh(too_many_joints).status().message(),
                   "joints; the joint block holds"));
    gl::MeshLayout blend_without_skin;
    blend_without_skin.lattice = shape;
    blend_without_skin.blend = true;
    CHECK(contains(f.renderer.create_mesh(blend_without_skin).status().message(),
                   "a blend stream needs both a lattice and joints"));
    CHECK(
        contains(f.renderer.create_texture(2, 2, std::vector<std::uint8_t>(15)).status().message(),
                 "15 bytes for 2x2 RGBA8"));
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}

TEST_CASE(
    "deform once, instance batches, the contract's bindings and lattice meshes refuse bad use") {
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    const gl::LatticeShape shape{5, 5, 5};
    gl::MeshLayout layout;
    layout.lattice = shape;
    Result<gl::MeshBuffers> mesh = f.renderer.create_mesh(layout);
    Result<gl::MeshBuffers> other = f.renderer.create_mesh(layout);
    REQUIRE(mesh.ok());
    REQUIRE(other.ok());
    const std::vector<glm::vec3> positions(3, glm::vec3(0.5f)), normals(3, glm::vec3(0, 0, 1)),
        stu(3, glm::vec3(0.5f));
    const std::vector<std::uint32_t> cells = {0, 1, 2};
    gl::VertexStreams s;
    s.positions = positions;
    s.normals = normals;
    s.cells = cells;
    s.stu = stu;
    s.lattice_normals = normals;
    const gl::VertexRange all{0, 3};
    REQUIRE(mesh->upload_vertices(s, std::span(&all, 1)).ok());
    Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(shape, 0);
    REQUIRE(deformer.ok());
    Result<gl::DeformedVertices> deformed = f.renderer.create_deformed(*other);
    REQUIRE(deformed.ok());
    CHECK(contains(
        f.renderer.deform(*mesh, &*deformer, gl::Deformation::lattice, all, *deformed).message(),
        "the deformed vertices are another mesh's"));
    Result<gl::DeformedVertices> mine = f.renderer.create_deformed(*mesh);
    REQUIRE(mine.ok());
    CHECK(contains(
        f.renderer.deform(*mesh, &*deformer, gl::Deformation::lattice, all, *mine).message(),
        "set_control_points was never called"));
    CHECK(
        contains(f.renderer.deform(*mesh, &*deformer, gl::Deformation::none, all, *mine).message(),
                 "Deformation::none deforms nothing"));
    CHECK(contains(f.renderer.bind_deformer(*deformer, gl::FfdPath::buffer, 0, {}).message(),
                   "set_control_points was never called"));

    Result<gl::InstanceBatch> batch = f.renderer.create_batch(shape, 2, 3);
    REQUIRE(batch.ok());
    std::vector<glm::vec3> points(shape.control_point_count(), glm::vec3(1.0f));
    const std::vector<glm::mat4> joints(2, glm::mat4(1.0f));
    CHECK(contains(batch->set_instance(3, points, joints).message(), "instance 3 of a batch of 3"));
    CHECK(contains(batch->set_instance(0, points, {}).message(),
                   "125 control points and 0 joint matrices for 125 and 2"));
    points[9].y = std::numeric_limits<float>::quiet_NaN();
    CHECK(contains(batch->set_instance(0, points, joints).message(),
                   "control point 9 is not finite"));
    points[9].y = 1.0f;
    REQUIRE(batch->set_instance(0, points, joints).ok());
    CHECK(contains(batch->set_count(2).message(), "instance 1 was never set"));
    CHECK(contains(f.renderer.create_batch({5, 5, 2}, 0, 1).status().message(), "a 5x5x2 lattice"));
    const gl::IndexRange triangle{0, 3};
    const std::vector<std::uint32_t> indices = {0, 1, 2};
    REQUIRE(mesh->upload_indices(indices, std::span(&triangle, 1)).ok());
    REQUIRE(mesh->set_draw_ranges(gl::Deformation::lattice, std::span(&triangle, 1)).ok());
    CHECK(contains(f.renderer.draw_instances(*mesh, *batch, gl::Camera{}).message(),
                   "the batch has no instances"));
    Result<gl::InstanceBatch> wrong = f.renderer.create_batch({6, 5, 5}, 0, 1);
    REQUIRE(wrong.ok());
    REQUIRE(wrong->set_instance(0, std::vector<glm::vec3>(150, glm::vec3(0.0f)), {}).ok());
    REQUIRE(wrong->set_count(1).ok());
    CHECK(contains(f.renderer.draw_instances(*mesh, *wrong, gl::Camera{}).message(),
                   "the batch's 6x5x5 lattice is not the mesh's 5x5x5"));

    // A lattice mesh checks what a refinement hands it.
    Result<gl::LatticeMesh> lattice_mesh = gl::LatticeMesh::create(f.renderer, shape, 0, 4, 2);
    REQUIRE(lattice_mesh.ok());
    std::vector<refine::RefineVertex> vertices(3);
    for (refine::RefineVertex& v : vertices)
        v.embedding = {0, glm::vec3(0.5f)};
    const refine::IndexRange all_vertices{0, 3};
    const std::vector<std::uint32_t> beyond = {0, 1, 3};
    const refine::IndexRange all_indices{0, 3};
    CHECK(contains(
        lattice_mesh
            ->update({}, vertices, std::span(&all_vertices, 1), beyond, std::span(&all_indices, 1))
            .message(),
        "index 2 is vertex 3 of 3"));
    const std::vector<std::uint32_t> nine(9, 0);
    CHECK(contains(
        lattice_mesh
            ->update({}, vertices, std::span(&all_vertices, 1), nine, std::span(&all_indices, 1))
            .message(),
        "for room for 4 vertices and 2 triangles"));
    // The second uv set and colours: one per vertex where the mesh has them, none where not.
    const std::vector<std::uint32_t> corners = {0, 1, 2};
    const std::vector<glm::vec2> uv1(3, glm::vec2(0.5f));
    gl::LatticeMeshAttributes attributes;
    attributes.added_uv1 = uv1;
    CHECK(lattice_mesh
              ->update({}, vertices, std::span(&all_vertices, 1), corners,
                       std::span(&all_indices, 1), attributes)
              .message() ==
          "GL: lattice mesh: 0 + 3 uv1 coordinates for 0 + 3 vertices (the mesh "
          "does not have them)");
    gl::LatticeMeshStreams streams;
    streams.uv1 = streams.colors = true;
    Result<gl::LatticeMesh> with_streams =
        gl::LatticeMesh::create(f.renderer, shape, 0, 4, 2, nullptr, streams);
    REQUIRE(with_streams.ok());
    CHECK(with_streams->buffers().layout().uv1);
    CHECK(with_streams->buffers().layout().colors);
    CHECK(with_streams
              ->update({}, vertices, std::span(&all_vertices, 1), corners,
                       std::span(&all_indices, 1), attributes)
              .message() ==
          "GL: lattice mesh: 0 + 0 colours for 0 + 3 vertices (the mesh has them)");
    const std::vector<glm::vec4> colours(3, glm::vec4(1.0f));
    attributes.added_colors = colours;
    CHECK(with_streams
              ->update({}, vertices, std::span(&all_vertices, 1), corners,
                       std::span(&all_indices, 1), attributes)
              .ok());
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}
