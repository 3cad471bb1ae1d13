#include "fuzz_support.h"

#include <latticeskin/common/binary_file.h>
#include <latticeskin/procedural/creature.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <latticeskin/anim/instance.h>
#include <latticeskin/gltf/image_decode.h>
#include <latticeskin/gltf/writer.h>
#include <latticeskin/lattice/deform.h>
#include <latticeskin/lattice/embed.h>
#include <latticeskin/lattice/evaluate.h>
#include <latticeskin/lattice/lattice_file.h>

namespace latticeskin::fuzz {

void finding(const std::string& what) {
    std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

gltf::ImportOptions import_options() {
    gltf::ImportOptions options;
    options.max_file_bytes = std::uint64_t(1) << 22;
    options.max_accessor_values = std::uint64_t(1) << 18;
    options.max_total_values = std::uint64_t(1) << 20;
    options.max_image_pixels = std::uint64_t(1) << 16;
    return options;
}

void check_refusal(const Status& status, std::string_view name) {
    const std::string& message = status.message();
    if (!message.starts_with(std::string(name) + ": "))
        finding("the message does not name the input: " + message);
    // (A prefix: messages quote the input, which the fuzzer fills with the strings it finds.)
    if (message.starts_with(std::string(name) + ": imported model fails validation"))
        finding(message);
}

namespace {

void check(const Status& status, const char* what) {
    if (!status.ok()) finding(std::string(what) + ": " + status.message());
}

// The structure a write and a second import keep.
bool same_structure(const anim::Model& a, const anim::Model& b) {
    if (a.skeleton.joint_count() != b.skeleton.joint_count() ||
        a.meshes.size() != b.meshes.size() || a.skins.size() != b.skins.size() ||
        a.clips.size() != b.clips.size() || a.mesh_instances.size() != b.mesh_instances.size() ||
        a.images.size() != b.images.size())
        return false;
    for (std::size_t m = 0; m < a.meshes.size(); ++m) {
        if (a.meshes[m].primitives.size() != b.meshes[m].primitives.size()) return false;
        for (std::size_t p = 0; p < a.meshes[m].primitives.size(); ++p) {
            const anim::Primitive& pa = a.meshes[m].primitives[p];
            const anim::Primitive& pb = b.meshes[m].primitives[p];
            if (pa.vertex_count() != pb.vertex_count() || pa.indices != pb.indices ||
                pa.topology != pb.topology)
                return false;
        }
    }
    for (std::size_t c = 0; c < a.clips.size(); ++c) {
        if (a.clips[c].tracks.size() != b.clips[c].tracks.size()) return false;
    }
    return true;
}

void write_and_import_again(const anim::Model& model, gltf::Container container) {
    const Result<latticeskin::Vector<std::uint8_t>> written = gltf::write_model(model, container);
    if (!written) finding("an imported model does not write: " + written.status().message());
    // Default limits: writing may expand (strips become triangles).
    const Result<anim::Model> again = gltf::import_memory(*written, "rewritten");
    if (!again) finding("a written model does not import: " + again.status().message());
    if (!same_structure(model, *again)) finding("a written model imports differently");
}

void deform_everything(anim::ModelInstance& instance) {
    const anim::Model& model = instance.model();
    latticeskin::Vector<glm::vec3> positions;
    latticeskin::Vector<glm::vec3> normals;
    for (std::uint32_t i = 0; i < model.mesh_instances.size(); ++i) {
        const anim::Mesh& mesh = model.meshes[model.mesh_instances[i].mesh];
        for (std::uint32_t p = 0; p < mesh.primitives.size(); ++p) {
            const anim::Primitive& primitive = mesh.primitives[p];
            positions.resize(primitive.vertex_count());
            normals.resize(primitive.normals.size());
            check(instance.deform(i, p, positions, normals), "deform");
        }
    }
}

void play_everything(const std::shared_ptr<const anim::Model>& model) {
    anim::ModelInstance instance(model);
    deform_everything(instance);  // the rest pose
    const std::uint32_t clips = std::uint32_t(std::min<std::size_t>(model->clips.size(), 4));
    for (std::uint32_t c = 0; c < clips; ++c) {
        const float duration = model->clips[c].duration;
        check(instance.animator().play(c, anim::WrapMode::loop, 1.0f, 0.37f * duration), "play");
        check(instance.update(1.0f / 60.0f), "update");
        deform_everything(instance);
    }
    if (clips >= 2) {
        check(instance.animator().cross_fade(clips - 1, 0.25f), "cross_fade");
        check(instance.update(0.1f), "update");
        deform_everything(instance);
    }
}

}  // namespace

void import_and_exercise(std::span<const std::uint8_t> bytes, std::string_view name,
                         gltf::Container container) {
    Result<anim::Model> imported = gltf::import_memory(bytes, name, {}, import_options());
    if (!imported) {
        check_refusal(imported.status(), name);
        return;
    }
    for (const anim::Image& image : imported->images)
        (void)gltf::decode_image(image, import_options().max_image_pixels);
    write_and_import_again(*imported, container);
    play_everything(std::make_shared<const anim::Model>(std::move(imported).value()));
}

void exercise_lattice(const lattice::Lattice& lattice, std::span<const std::uint8_t> bytes) {
    const latticeskin::Vector<std::uint8_t> saved = lattice::save_lattice(lattice);
    if (!std::equal(saved.begin(), saved.end(), bytes.begin(), bytes.end()))
        finding("a loaded lattice does not save to the bytes it came from");

    // Points of the region: its corners and centre, and cell centres and corners.
    const lattice::LatticeDims& dims = lattice.dims();
    const lattice::Aabb& region = lattice.region_bounds();
    latticeskin::Vector<glm::dvec3> points;
    for (int corner = 0; corner < 8; ++corner) {
        points.push_back(glm::mix(region.min, region.max,
                                  glm::dvec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1)));
    }
    points.push_back(0.5 * (region.min + region.max));
    const std::uint32_t cells = lattice.cell_count();
    const std::uint32_t step = std::max(1u, cells / 8);
    for (std::uint32_t cell = 0; cell < cells; cell += step) {
        for (const double at : {0.0, 0.5, 1.0}) {
            points.push_back(lattice::evaluate_ffd(dims, lattice.rest_points(),
                                                   lattice::EmbeddingD{cell, glm::dvec3(at)}));
        }
    }
    const glm::dvec3 extent = lattice.control_bounds().extent();
    const glm::dvec3 far =
        glm::max(glm::abs(lattice.control_bounds().min), glm::abs(lattice.control_bounds().max));
    const double rounding = 1e-9 * std::max({far.x, far.y, far.z, extent.x, extent.y, extent.z});
    latticeskin::Vector<lattice::Embedding> embeddings;
    latticeskin::Vector<glm::vec3> rest;
    for (const glm::dvec3& x : points) {
        const lattice::EmbedResult result = lattice::embed_point(lattice, x);
        if (result.outcome != lattice::EmbedOutcome::inside) continue;
        const lattice::EmbeddingD& e = result.embedding;
        if (e.cell >= cells || !lattice::inside_unit_cube(e.stu, 0.0))
            finding("an embedding outside its lattice");
        const double error = glm::length(lattice::evaluate_ffd(dims, lattice.rest_points(), e) - x);
        if (!(error <= 1e-6 * lattice.cell_size(e.cell) + rounding))
            finding("a point embedded in a cell that does not hold it");
        embeddings.push_back(lattice::to_float(e));
        rest.push_back(glm::vec3(x));
    }
    const Result<lattice::CellGroupedEmbeddings> groups =
        lattice::CellGroupedEmbeddings::create(dims, embeddings, rest);
    check(groups.status(), "grouping embeddings");
    latticeskin::Vector<glm::vec3> out(rest.size());
    const latticeskin::Vector<glm::vec3> control_points = lattice.rest_points_float();
    const lattice::FfdDeformJob deform{&*groups, control_points, out};
    check(deform.validate(), "ffd deform");
    if (!deform.run()) finding("ffd deform: run refuses what validate accepts");
}

void load_as_is_and_sealed(std::span<const std::uint8_t> bytes,
                           void (*load)(std::span<const std::uint8_t> bytes)) {
    load(bytes);
    constexpr std::size_t checksum_at = 24;  // binary_file.h: magic, version, reserved, size
    if (bytes.size() < file_header_size) return;
    latticeskin::Vector<std::uint8_t> sealed(bytes.begin(), bytes.end());
    const std::uint64_t hash = fnv1a64(std::span(sealed).subspan(file_header_size));
    for (int i = 0; i < 8; ++i)
        sealed[checksum_at + std::size_t(i)] = std::uint8_t(hash >> (8 * i));
    if (!std::equal(sealed.begin(), sealed.begin() + file_header_size, bytes.begin())) load(sealed);
}

std::shared_ptr<const anim::Model> bake_model() {
    static const std::shared_ptr<const anim::Model> model = [] {
        Result<anim::Model> built = procedural::build_creature(procedural::bending_tube());
        if (!built) finding("the bending tube does not build: " + built.status().message());
        return std::make_shared<const anim::Model>(std::move(built).value());
    }();
    return model;
}

}  // namespace latticeskin::fuzz
