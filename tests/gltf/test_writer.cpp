// The writer and importer are inverses: a model written and imported again is the same model.
#include <doctest/doctest.h>

#include <cmath>

#include <latticeskin/gltf/image_decode.h>
#include <latticeskin/gltf/writer.h>

#include "models.h"
#include "raw_gltf.h"

using namespace latticeskin;

namespace {

bool close(const glm::quat& a, const glm::quat& b) {
    return std::abs(glm::dot(a, b)) > 1.0f - 1e-6f;
}

void check_same(const anim::Model& a, const anim::Model& b) {
    REQUIRE(a.skeleton.joint_count() == b.skeleton.joint_count());
    CHECK(a.skeleton.names == b.skeleton.names);
    CHECK(a.skeleton.parents == b.skeleton.parents);
    CHECK(a.skeleton.source_nodes == b.skeleton.source_nodes);
    for (std::uint32_t j = 0; j < a.skeleton.joint_count(); ++j) {
        CHECK(a.skeleton.rest[j].translation == b.skeleton.rest[j].translation);
        CHECK(a.skeleton.rest[j].scale == b.skeleton.rest[j].scale);
        CHECK(close(a.skeleton.rest[j].rotation, b.skeleton.rest[j].rotation));
    }
    REQUIRE(a.meshes.size() == b.meshes.size());
    for (std::size_t m = 0; m < a.meshes.size(); ++m) {
        CHECK(a.meshes[m].name == b.meshes[m].name);
        CHECK(a.meshes[m].default_weights == b.meshes[m].default_weights);
        REQUIRE(a.meshes[m].primitives.size() == b.meshes[m].primitives.size());
        for (std::size_t p = 0; p < a.meshes[m].primitives.size(); ++p) {
            const anim::Primitive& x = a.meshes[m].primitives[p];
            const anim::Primitive& y = b.meshes[m].primitives[p];
            CHECK(x.topology == y.topology);
            CHECK(x.positions == y.positions);
            CHECK(x.normals == y.normals);
            CHECK(x.tangents == y.tangents);
            CHECK(x.uv0 == y.uv0);
            CHECK(x.uv1 == y.uv1);
            CHECK(x.colors == y.colors);
            CHECK(x.indices == y.indices);
            CHECK(x.material == y.material);
            CHECK(x.influences.per_vertex == y.influences.per_vertex);
            CHECK(x.influences.joints == y.influences.joints);
            for (std::size_t i = 0; i < x.influences.weights.size(); ++i) {
                CHECK(std::abs(x.influences.weights[i] - y.influences.weights[i]) < 1e-7f);
            }
            REQUIRE(x.morph_targets.size() == y.morph_targets.size());
            for (std::size_t t = 0; t < x.morph_targets.size(); ++t) {
                CHECK(x.morph_targets[t].positions == y.morph_targets[t].positions);
                CHECK(x.morph_targets[t].normals == y.morph_targets[t].normals);
            }
            CHECK(x.bounds_min == y.bounds_min);
            CHECK(x.bounds_max == y.bounds_max);
        }
    }
    REQUIRE(a.skins.size() == b.skins.size());
    for (std::size_t s = 0; s < a.skins.size(); ++s) {
        CHECK(a.skins[s].name == b.skins[s].name);
        CHECK(a.skins[s].joints == b.skins[s].joints);
        CHECK(a.skins[s].inverse_bind_matrices == b.skins[s].inverse_bind_matrices);
        CHECK(a.skins[s].skeleton_root == b.skins[s].skeleton_root);
    }
    REQUIRE(a.mesh_instances.size() == b.mesh_instances.size());
    for (std::size_t i = 0; i < a.mesh_instances.size(); ++i) {
        CHECK(a.mesh_instances[i].joint == b.mesh_instances[i].joint);
        CHECK(a.mesh_instances[i].mesh == b.mesh_instances[i].mesh);
        CHECK(a.mesh_instances[i].skin == b.mesh_instances[i].skin);
        CHECK(a.mesh_instances[i].first_morph_weight == b.mesh_instances[i].first_morph_weight);
    }
    CHECK(a.rest_morph_weights == b.rest_morph_weights);
    REQUIRE(a.clips.size() == b.clips.size());
    for (std::size_t c = 0; c < a.clips.size(); ++c) {
        const anim::AnimationClip& x = a.clips[c];
        const anim::AnimationClip& y = b.clips[c];
        CHECK(x.name == y.name);
        CHECK(x.duration == y.duration);
        REQUIRE(x.tracks.size() == y.tracks.size());
        for (std::size_t t = 0; t < x.tracks.size(); ++t) {
            CHECK(x.tracks[t].path == y.tracks[t].path);
            CHECK(x.tracks[t].interpolation == y.tracks[t].interpolation);
            CHECK(x.tracks[t].target == y.tracks[t].target);
            CHECK(x.tracks[t].width == y.tracks[t].width);
            const std::span<const float> tx = x.track_times(x.tracks[t]);
            const std::span<const float> ty = y.track_times(y.tracks[t]);
            CHECK(std::equal(tx.begin(), tx.end(), ty.begin(), ty.end()));
            const std::span<const float> vx = x.track_values(x.tracks[t]);
            const std::span<const float> vy = y.track_values(y.tracks[t]);
            REQUIRE(vx.size() == vy.size());
            for (std::size_t i = 0; i < vx.size(); ++i)
                CHECK(std::abs(vx[i] - vy[i]) < 1e-7f);
        }
    }
    REQUIRE(a.materials.size() == b.materials.size());
    CHECK(a.materials[0].name == b.materials[0].name);
    CHECK(a.materials[0].base_color_factor == b.materials[0].base_color_factor);
    CHECK(a.materials[0].base_color_texture == b.materials[0].base_color_texture);
    CHECK(a.materials[0].base_color_texcoord == b.materials[0].base_color_texcoord);
    CHECK(a.materials[0].emissive_factor == b.materials[0].emissive_factor);
    CHECK(a.materials[0].emissive_texture == b.materials[0].emissive_texture);
    CHECK(a.materials[0].alpha_mode == b.materials[0].alpha_mode);
    CHECK(a.materials[0].alpha_cutoff == b.materials[0].alpha_cutoff);
    CHECK(a.materials[0].double_sided == b.materials[0].double_sided);
    REQUIRE(a.textures.size() == b.textures.size());
    CHECK(a.textures[0].image == b.textures[0].image);
    CHECK(a.textures[0].wrap_s == b.textures[0].wrap_s);
    CHECK(a.textures[0].wrap_t == b.textures[0].wrap_t);
    CHECK(a.textures[0].mag_filter == b.textures[0].mag_filter);
    CHECK(a.textures[0].min_filter == b.textures[0].min_filter);
    REQUIRE(a.images.size() == b.images.size());
    CHECK(a.images[0].encoded == b.images[0].encoded);
    CHECK(a.images[0].width == b.images[0].width);
    CHECK(a.images[0].height == b.images[0].height);
    CHECK(a.scenes.size() == b.scenes.size());
    CHECK(a.scenes[0].roots == b.scenes[0].roots);
    CHECK(a.default_scene == b.default_scene);
}

}  // namespace

TEST_CASE("written and imported again, a model keeps everything") {
    const anim::Model original = test::everything_model();
    REQUIRE(original.validate().ok());
    for (const gltf::Container container : {gltf::Container::glb, gltf::Container::gltf_embedded}) {
        const Result<latticeskin::Vector<std::uint8_t>> bytes =
            gltf::write_model(original, container);
        REQUIRE_MESSAGE(bytes.ok(), bytes.status().message());
        const test::Imported imported = test::import_bytes(*bytes, "everything");
        REQUIRE_MESSAGE(imported.model.ok(), test::error_of(imported));
        CHECK(imported.warnings ==
              std::vector<std::string>{"everything: meshes[1].primitives[0]: LINES imported but "
                                       "neither refined nor drawn"});
        check_same(original, *imported.model);
    }
}

TEST_CASE("the writer refuses a model that does not validate, and one glTF cannot hold") {
    anim::Model broken = test::bending_arm();
    broken.skins[0].joints[0] = 9;
    CHECK(gltf::write_model(broken, gltf::Container::glb).status().message() ==
          "skins[0]: joint 0 is 9 of 3, or its inverse bind matrix is not finite");
    anim::Model two_meshes = test::bending_arm();
    two_meshes.add_mesh_instance(2, 0, -1);
    CHECK(gltf::write_model(two_meshes, gltf::Container::glb).status().message() ==
          "joint 2 has two mesh instances (a glTF node holds one mesh)");
}

TEST_CASE("images decode to RGBA on demand, within a pixel limit") {
    anim::Image image;
    image.encoded = test::two_pixel_png();
    const Result<gltf::DecodedImage> decoded = gltf::decode_image(image);
    REQUIRE_MESSAGE(decoded.ok(), decoded.status().message());
    CHECK(decoded->width == 2);
    CHECK(decoded->height == 1);
    CHECK(decoded->rgba == latticeskin::Vector<std::uint8_t>{255, 0, 0, 255, 0, 255, 0, 255});
    image.name = "tiny";
    CHECK(gltf::decode_image(image, 1).status().message() ==
          "image \"tiny\": 2 x 1 pixels exceed the limit of 1");
    image.encoded = {1, 2, 3, 4};
    CHECK(gltf::decode_image(image).status().message().starts_with(
        "image \"tiny\": not a format stb_image decodes"));
}
