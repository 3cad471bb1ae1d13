// Transform-feedback parity: what the GPU programs compute for each vertex, against the CPU
// reference in double precision.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <latticeskin/demo/bending_cylinder.h>

#include "gl_test_support.h"

using namespace latticeskin;
using namespace latticeskin::test;

namespace {

constexpr gl::LatticeShape kShape{7, 6, 5};

struct LatticeMesh {
    gl::MeshBuffers mesh;
    gl::DeformerBuffers deformer;
};

LatticeMesh upload(gl::Renderer& renderer, const TestLattice& lattice, const EmbeddedVertices& v) {
    gl::MeshLayout layout;
    layout.lattice = lattice.shape;
    Result<gl::MeshBuffers> mesh = renderer.create_mesh(layout);
    REQUIRE_MESSAGE(mesh.ok(), mesh.status().message());
    gl::VertexStreams streams;
    streams.positions = v.positions;
    streams.normals = v.normals;
    streams.cells = v.cells;
    streams.stu = v.stu;
    streams.lattice_normals = v.lattice_normals;
    const gl::VertexRange all{0, static_cast<std::uint32_t>(v.positions.size())};
    const Status uploaded = mesh->upload_vertices(streams, std::span(&all, 1));
    REQUIRE_MESSAGE(uploaded.ok(), uploaded.message());
    Result<gl::DeformerBuffers> deformer = renderer.create_deformer(lattice.shape, 0);
    REQUIRE_MESSAGE(deformer.ok(), deformer.status().message());
    const std::vector<glm::vec3> points = to_float(lattice.deformed);
    REQUIRE(deformer->set_control_points(points).ok());
    return {std::move(mesh).value(), std::move(deformer).value()};
}

struct Errors {
    double position = 0;  // fraction of the diagonal
    double normal = 0;    // per component of unit normals
};

Errors compare(const EmbeddedVertices& v, const std::vector<glm::vec3>& positions,
               const std::vector<glm::vec3>& normals) {
    const double scale = diagonal(v.expected_positions);
    Errors errors;
    for (std::size_t i = 0; i < positions.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            errors.position = std::max(
                errors.position, std::abs(positions[i][c] - v.expected_positions[i][c]) / scale);
            if (!normals.empty()) {
                errors.normal =
                    std::max(errors.normal, std::abs(normals[i][c] - v.expected_normals[i][c]));
            }
        }
    }
    return errors;
}

}  // namespace

TEST_CASE("every FFD path matches Eq. 1 on the CPU within 1e-5 of the diagonal, normals included") {
    const TestLattice lattice = make_lattice(kShape);
    const EmbeddedVertices v = embed_random_vertices(lattice, 3000, 7, 0);
    for (int p = 0; p < gl::kFfdPathCount; ++p) {
        const auto path = static_cast<gl::FfdPath>(p);
        const std::string path_name = gl::to_string(path);
        CAPTURE(path_name);
        GlFixture f = make_fixture(path);
        LatticeMesh m = upload(f.renderer, lattice, v);
        REQUIRE(f.renderer.ffd_path_for(m.deformer) == path);
        std::vector<glm::vec3> positions(v.positions.size()), normals(v.positions.size());
        const gl::VertexRange all{0, static_cast<std::uint32_t>(positions.size())};
        const Status status = f.renderer.deform_vertices(
            m.mesh, &m.deformer, gl::Deformation::lattice, all, positions, normals);
        REQUIRE_MESSAGE(status.ok(), status.message());
        const Errors errors = compare(v, positions, normals);
        MESSAGE(path_name, " path: position error ", errors.position,
                " of the diagonal, normal error ", errors.normal);
        CHECK(errors.position <= 1e-5);
        CHECK(errors.normal <= 1e-5);

        // The positions-only program (the wireframe's, and readback without normals) gives the
        // same positions, so passes of both kinds cannot disagree on depth.
        std::vector<glm::vec3> positions_only(positions.size());
        REQUIRE(
            f.renderer
                .deform_vertices(m.mesh, &m.deformer, gl::Deformation::lattice, all, positions_only)
                .ok());
        double difference = 0;
        for (std::size_t i = 0; i < positions.size(); ++i) {
            difference =
                std::max(difference, double(glm::length(positions[i] - positions_only[i])));
        }
        CHECK(difference <= 1e-6 * diagonal(v.expected_positions));
        CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
    }
}

TEST_CASE("vertices outside the lattice keep their rest position and normal") {
    const TestLattice lattice = make_lattice(kShape);
    const EmbeddedVertices v = embed_random_vertices(lattice, 400, 11, 5);
    for (const gl::FfdPath path : {gl::FfdPath::uniform, gl::FfdPath::texture}) {
        GlFixture f = make_fixture(path);
        LatticeMesh m = upload(f.renderer, lattice, v);
        std::vector<glm::vec3> positions(v.positions.size()), normals(v.positions.size());
        const gl::VertexRange all{0, static_cast<std::uint32_t>(positions.size())};
        REQUIRE(f.renderer
                    .deform_vertices(m.mesh, &m.deformer, gl::Deformation::lattice, all, positions,
                                     normals)
                    .ok());
        for (std::size_t i = 4; i < positions.size(); i += 5) {
            REQUIRE(v.cells[i] == gl::kOutsideLattice);
            CHECK(positions[i] == v.positions[i]);
            CHECK(glm::length(normals[i] - v.normals[i]) <= 1e-6);
        }
        CHECK(compare(v, positions, normals).position <= 1e-5);
    }
}

TEST_CASE("a lattice larger than the uniform block is drawn by another path, just as exactly") {
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    const gl::LatticeShape shape{17, 17, 16};  // 4624 control points
    REQUIRE(shape.control_point_count() > f.renderer.uniform_capacity());
    const TestLattice lattice = make_lattice(shape);
    const EmbeddedVertices v = embed_random_vertices(lattice, 500, 3);
    LatticeMesh m = upload(f.renderer, lattice, v);
    CHECK(f.renderer.ffd_path() == gl::FfdPath::uniform);
    CHECK(f.renderer.ffd_path_for(m.deformer) != gl::FfdPath::uniform);
    std::vector<glm::vec3> positions(v.positions.size()), normals(v.positions.size());
    const gl::VertexRange all{0, static_cast<std::uint32_t>(positions.size())};
    REQUIRE(
        f.renderer
            .deform_vertices(m.mesh, &m.deformer, gl::Deformation::lattice, all, positions, normals)
            .ok());
    const Errors errors = compare(v, positions, normals);
    CHECK(errors.position <= 1e-5);
    CHECK(errors.normal <= 1e-5);
}

TEST_CASE("linear blend skinning and the blend program match the CPU reference") {
    const TestLattice lattice = make_lattice(kShape);
    const EmbeddedVertices v = embed_random_vertices(lattice, 1000, 5);
    const std::uint32_t joint_count = 60;
    std::mt19937 random(9);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<glm::mat4> joints;
    for (std::uint32_t j = 0; j < joint_count; ++j) {
        const glm::vec3 axis =
            glm::normalize(glm::vec3(unit(random), unit(random), unit(random)) + 0.1f);
        const float angle = 3.0f * unit(random);
        const glm::vec3 scale(0.8f + 0.4f * unit(random), 0.8f + 0.4f * unit(random),
                              0.8f + 0.4f * unit(random));
        const float c = std::cos(angle), s = std::sin(angle);
        // Rodrigues' rotation, then a non-uniform scale and a translation.
        const glm::mat3 k(0, axis.z, -axis.y, -axis.z, 0, axis.x, axis.y, -axis.x, 0);
        const glm::mat3 rotation = glm::mat3(1.0f) + s * k + (1 - c) * k * k;
        glm::mat4 m(rotation * glm::mat3(glm::vec3(scale.x, 0, 0), glm::vec3(0, scale.y, 0),
                                         glm::vec3(0, 0, scale.z)));
        m[3] = glm::vec4(unit(random) - 0.5f, unit(random) - 0.5f, unit(random) - 0.5f, 1.0f) *
               glm::vec4(4, 4, 4, 1);
        joints.push_back(m);
    }
    std::vector<glm::u16vec4> influences;
    std::vector<glm::vec4> weights;
    std::vector<float> blend;
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        glm::u16vec4 joint;
        glm::vec4 weight;
        for (int k = 0; k < 4; ++k) {
            joint[k] = static_cast<std::uint16_t>(random() % joint_count);
            weight[k] = unit(random);
        }
        influences.push_back(joint);
        weights.push_back(weight / (weight.x + weight.y + weight.z + weight.w));
        blend.push_back(i % 3 == 0 ? 0.0f : i % 3 == 1 ? 1.0f : unit(random));
    }

    GlFixture f = make_fixture(gl::FfdPath::buffer);
    gl::MeshLayout layout;
    layout.lattice = kShape;
    layout.joint_count = joint_count;
    layout.blend = true;
    Result<gl::MeshBuffers> mesh = f.renderer.create_mesh(layout);
    REQUIRE(mesh.ok());
    gl::VertexStreams streams;
    streams.positions = v.positions;
    streams.normals = v.normals;
    streams.cells = v.cells;
    streams.stu = v.stu;
    streams.lattice_normals = v.lattice_normals;
    streams.joints = influences;
    streams.weights = weights;
    streams.blend = blend;
    const gl::VertexRange all{0, static_cast<std::uint32_t>(v.positions.size())};
    const Status uploaded = mesh->upload_vertices(streams, std::span(&all, 1));
    REQUIRE_MESSAGE(uploaded.ok(), uploaded.message());
    Result<gl::DeformerBuffers> deformer = f.renderer.create_deformer(kShape, joint_count);
    REQUIRE(deformer.ok());
    REQUIRE(deformer->set_control_points(to_float(lattice.deformed)).ok());
    REQUIRE(deformer->set_skinning_matrices(joints).ok());

    std::vector<glm::vec3> skinned(v.positions.size()), skinned_normals(v.positions.size());
    REQUIRE(f.renderer
                .deform_vertices(*mesh, &*deformer, gl::Deformation::direct, all, skinned,
                                 skinned_normals)
                .ok());
    std::vector<glm::vec3> mixed(v.positions.size()), mixed_normals(v.positions.size());
    REQUIRE(
        f.renderer
            .deform_vertices(*mesh, &*deformer, gl::Deformation::blend, all, mixed, mixed_normals)
            .ok());
    std::vector<glm::vec3> lattice_positions(v.positions.size()),
        lattice_normals(v.positions.size());
    REQUIRE(f.renderer
                .deform_vertices(*mesh, &*deformer, gl::Deformation::lattice, all,
                                 lattice_positions, lattice_normals)
                .ok());

    std::vector<glm::dvec3> expected(v.positions.size());
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        expected[i] = skin_position(joints, influences[i], weights[i], v.positions[i]);
    }
    const double scale = diagonal(expected);
    double skin_error = 0, skin_normal_error = 0, blend_error = 0, blend_normal_error = 0;
    for (std::size_t i = 0; i < v.positions.size(); ++i) {
        const glm::dvec3 normal = skin_normal(joints, influences[i], weights[i], v.normals[i]);
        skin_error =
            std::max(skin_error, glm::length(glm::dvec3(skinned[i]) - expected[i]) / scale);
        skin_normal_error =
            std::max(skin_normal_error, glm::length(glm::dvec3(skinned_normals[i]) - normal));
        const double b = blend[i];
        const glm::dvec3 mix_position = (1 - b) * v.expected_positions[i] + b * expected[i];
        const glm::dvec3 mix_normal = glm::normalize((1 - b) * v.expected_normals[i] + b * normal);
        blend_error =
            std::max(blend_error, glm::length(glm::dvec3(mixed[i]) - mix_position) / scale);
        blend_normal_error =
            std::max(blend_normal_error, glm::length(glm::dvec3(mixed_normals[i]) - mix_normal));
        // At either end the blend program lands exactly where the other program does, so a
        // vertex shared by triangles of two kinds does not crack.
        if (b == 0.0) CHECK(mixed[i] == lattice_positions[i]);
        if (b == 1.0) CHECK(mixed[i] == skinned[i]);
    }
    MESSAGE("skinning error ", skin_error, " (normals ", skin_normal_error, "), blend error ",
            blend_error, " (normals ", blend_normal_error, ")");
    CHECK(skin_error <= 1e-5);
    CHECK(skin_normal_error <= 1e-5);
    CHECK(blend_error <= 1e-5);
    CHECK(blend_normal_error <= 1e-5);
    CHECK(gl_error(f.renderer.gl()) == GL_NO_ERROR);
}

TEST_CASE("uploads send only the dirty ranges, and growing the buffers sends everything") {
    const TestLattice lattice = make_lattice(kShape);
    EmbeddedVertices v = embed_random_vertices(lattice, 300, 13);
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    LatticeMesh m = upload(f.renderer, lattice, v);
    const EmbeddedVertices moved = embed_random_vertices(lattice, 300, 14);
    // Change vertices 100..149 and 250..259 on the CPU, but send only 100..149.
    for (std::uint32_t i = 100; i < 150; ++i) {
        v.cells[i] = moved.cells[i];
        v.stu[i] = moved.stu[i];
        v.lattice_normals[i] = moved.lattice_normals[i];
    }
    for (std::uint32_t i = 250; i < 260; ++i)
        v.stu[i] = moved.stu[i];
    gl::VertexStreams streams;
    streams.positions = v.positions;
    streams.normals = v.normals;
    streams.cells = v.cells;
    streams.stu = v.stu;
    streams.lattice_normals = v.lattice_normals;
    const gl::VertexRange dirty{100, 50};
    REQUIRE(m.mesh.upload_vertices(streams, std::span(&dirty, 1)).ok());
    std::vector<glm::vec3> positions(300), normals(300);
    REQUIRE(f.renderer
                .deform_vertices(m.mesh, &m.deformer, gl::Deformation::lattice, {0, 300}, positions,
                                 normals)
                .ok());
    const EmbeddedVertices original = embed_random_vertices(lattice, 300, 13);
    const double tolerance = 1e-5 * diagonal(original.expected_positions);
    for (std::uint32_t i = 0; i < 300; ++i) {
        const glm::dvec3 expected =
            i >= 100 && i < 150 ? moved.expected_positions[i] : original.expected_positions[i];
        CHECK(glm::length(glm::dvec3(positions[i]) - expected) <= tolerance);
    }

    // 400 vertices outgrow the buffers: everything is uploaded whatever the dirty ranges say.
    const EmbeddedVertices grown = embed_random_vertices(lattice, 400, 15);
    streams.positions = grown.positions;
    streams.normals = grown.normals;
    streams.cells = grown.cells;
    streams.stu = grown.stu;
    streams.lattice_normals = grown.lattice_normals;
    REQUIRE(m.mesh.upload_vertices(streams, {}).ok());
    CHECK(m.mesh.vertex_count() == 400);
    positions.resize(400);
    normals.resize(400);
    REQUIRE(f.renderer
                .deform_vertices(m.mesh, &m.deformer, gl::Deformation::lattice, {0, 400}, positions,
                                 normals)
                .ok());
    for (std::uint32_t i = 0; i < 400; ++i) {
        CHECK(glm::length(glm::dvec3(positions[i]) - grown.expected_positions[i]) <= tolerance);
    }
}

TEST_CASE(
    "check_paths measures the texture path against the uniform reference and picks an eligible "
    "path") {
    GlFixture f = make_fixture(gl::FfdPath::uniform);
    Result<gl::PathCheck> check = f.renderer.check_paths();
    REQUIRE_MESSAGE(check.ok(), check.status().message());
    MESSAGE("texture error ", check->texture_position_error, " (normals ",
            check->texture_normal_error, "), buffer error ", check->buffer_position_error,
            "; ms uniform ", check->milliseconds[0], " texture ", check->milliseconds[1],
            " buffer ", check->milliseconds[2], "; picks ",
            std::string(gl::to_string(check->fastest_eligible)));
    CHECK(check->texture_eligible == (std::max(check->texture_position_error,
                                               check->texture_normal_error) <= check->tolerance));
    // The buffer path runs the uniform path's arithmetic on the same floats.
    CHECK(check->buffer_eligible);
    CHECK(check->buffer_position_error <= 1e-7);
    const gl::FfdPath chosen = check->fastest_eligible;
    CHECK((chosen != gl::FfdPath::texture || check->texture_eligible));
    for (int p = 0; p < gl::kFfdPathCount; ++p)
        CHECK(check->milliseconds[p] > 0.0);
    CHECK(f.renderer.ffd_path() == gl::FfdPath::uniform);  // checking does not switch paths
    CHECK(f.renderer.path_check().has_value());
}

TEST_CASE(
    "deform once writes what the vertex stage computes, by compute and by transform feedback") {
    constexpr gl::LatticeShape shape{8, 10, 8};
    constexpr std::uint32_t joints = 12;
    const demo::BendingCylinder cylinder = demo::make_bending_cylinder(40, 30, shape, joints);
    const auto n = static_cast<std::uint32_t>(cylinder.positions.size());
    std::vector<float> blend(n);
    for (std::uint32_t v = 0; v < n; ++v)
        blend[v] = float(v % 7) / 6.0f;
    // Thirds of the vertices per program: lattice, direct, blend.
    const gl::VertexRange ranges[3] = {{0, n / 3}, {n / 3, n / 3}, {2 * (n / 3), n - 2 * (n / 3)}};
    const gl::Deformation kinds[3] = {gl::Deformation::lattice, gl::Deformation::direct,
                                      gl::Deformation::blend};
    for (const gl::DeformMethod method :
         {gl::DeformMethod::compute, gl::DeformMethod::transform_feedback}) {
        CAPTURE(std::string(gl::to_string(method)));
        Result<offscreen::Context> context =
            offscreen::Context::create(offscreen::Backend::osmesa, 16, 16);
        REQUIRE(context.ok());
        gl::RendererOptions options;
        options.ffd_path = gl::FfdPath::buffer;
        options.deform_method = method;
        Result<gl::Renderer> renderer = gl::Renderer::create(context->get_proc_address(), options);
        REQUIRE_MESSAGE(renderer.ok(), renderer.status().message());
        CHECK(renderer->deform_method() == method);
        gl::MeshLayout layout;
        layout.lattice = shape;
        layout.joint_count = joints;
        layout.uvs = true;
        layout.blend = true;
        Result<gl::MeshBuffers> mesh = renderer->create_mesh(layout);
        REQUIRE(mesh.ok());
        gl::VertexStreams streams = cylinder.streams();
        streams.blend = blend;
        const gl::VertexRange all{0, n};
        REQUIRE(mesh->upload_vertices(streams, std::span(&all, 1)).ok());
        Result<gl::DeformerBuffers> deformer = renderer->create_deformer(shape, joints);
        REQUIRE(deformer.ok());
        REQUIRE(deformer->set_control_points(demo::bent_control_points(shape, 0.7f)).ok());
        REQUIRE(deformer->set_skinning_matrices(cylinder.skinning_matrices).ok());
        Result<gl::DeformedVertices> deformed = renderer->create_deformed(*mesh);
        REQUIRE(deformed.ok());
        for (int k = 0; k < 3; ++k) {
            const Status status =
                renderer->deform(*mesh, &*deformer, kinds[k], ranges[k], *deformed);
            REQUIRE_MESSAGE(status.ok(), status.message());
        }
        const gl::GlFunctions& gl = renderer->gl();
        std::vector<float> written(std::size_t(n) * 6);
        gl.BindBuffer(GL_COPY_READ_BUFFER, deformed->buffer());
        gl.GetBufferSubData(GL_COPY_READ_BUFFER, 0, static_cast<GLsizeiptr>(written.size() * 4),
                            written.data());
        gl.BindBuffer(GL_COPY_READ_BUFFER, 0);
        double position = 0, normal = 0, extent = 0;
        for (int k = 0; k < 3; ++k) {
            std::vector<glm::vec3> positions(ranges[k].count), normals(ranges[k].count);
            REQUIRE(
                renderer
                    ->deform_vertices(*mesh, &*deformer, kinds[k], ranges[k], positions, normals)
                    .ok());
            for (std::uint32_t i = 0; i < ranges[k].count; ++i) {
                const float* record = &written[std::size_t(ranges[k].first + i) * 6];
                for (int c = 0; c < 3; ++c) {
                    position = std::max(position, double(std::abs(record[c] - positions[i][c])));
                    normal = std::max(normal, double(std::abs(record[3 + c] - normals[i][c])));
                    extent = std::max(extent, double(std::abs(positions[i][c])));
                }
            }
        }
        MESSAGE(std::string(gl::to_string(method)), ": largest difference from the vertex stage ",
                position, " (positions up to ", extent, "), normals ", normal);
        CHECK(position <= 1e-6 * extent);
        CHECK(normal <= 1e-5);
        CHECK(gl_error(gl) == GL_NO_ERROR);
    }
}
