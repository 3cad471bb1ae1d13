// The shared sample models: every variant imports cleanly, the .glb and embedded variants of a
// model hold its .gltf's data, and memory loads equal file loads.
#include <doctest/doctest.h>

#include <fstream>
#include <iterator>

#include <latticeskin/gltf/image_decode.h>

#include "raw_gltf.h"
#include "test_support.h"

using namespace latticeskin;

namespace {

std::vector<std::filesystem::path> model_files(const std::filesystem::path& shared) {
    std::vector<std::filesystem::path> files;
    for (const auto& entry :
         std::filesystem::recursive_directory_iterator(shared / "assets/gltf")) {
        const std::string extension = entry.path().extension().string();
        if (extension == ".gltf" || extension == ".glb") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

Result<anim::Model> import_quietly(const std::filesystem::path& path,
                                   std::vector<std::string>& warnings) {
    gltf::ImportOptions options;
    options.log = LogSink{[](void* user, LogLevel, std::string_view message) {
                              static_cast<std::vector<std::string>*>(user)->emplace_back(message);
                          },
                          &warnings};
    return gltf::import_file(path, options);
}

// Exact equality of two imports of the same data: the variants share the same buffers (only
// their container differs: .bin file, GLB chunk or base64 data URI), so every float must
// decode to the same bits, and no tolerance is needed.
bool check_same_data(const anim::Model& a, const anim::Model& b) {
    CHECK(a.skeleton.names == b.skeleton.names);
    CHECK(a.skeleton.parents == b.skeleton.parents);
    CHECK(a.skeleton.source_nodes == b.skeleton.source_nodes);
    REQUIRE(a.skeleton.rest.size() == b.skeleton.rest.size());
    for (std::size_t j = 0; j < a.skeleton.rest.size(); ++j) {
        CHECK(a.skeleton.rest[j].translation == b.skeleton.rest[j].translation);
        CHECK(a.skeleton.rest[j].rotation == b.skeleton.rest[j].rotation);
        CHECK(a.skeleton.rest[j].scale == b.skeleton.rest[j].scale);
    }
    REQUIRE(a.skins.size() == b.skins.size());
    for (std::size_t s = 0; s < a.skins.size(); ++s) {
        INFO("skin ", s);
        CHECK(a.skins[s].joints == b.skins[s].joints);
        CHECK(a.skins[s].skeleton_root == b.skins[s].skeleton_root);
        CHECK(a.skins[s].inverse_bind_matrices == b.skins[s].inverse_bind_matrices);
    }
    REQUIRE(a.mesh_instances.size() == b.mesh_instances.size());
    for (std::size_t i = 0; i < a.mesh_instances.size(); ++i) {
        CHECK(a.mesh_instances[i].joint == b.mesh_instances[i].joint);
        CHECK(a.mesh_instances[i].mesh == b.mesh_instances[i].mesh);
        CHECK(a.mesh_instances[i].skin == b.mesh_instances[i].skin);
    }
    REQUIRE(a.meshes.size() == b.meshes.size());
    for (std::size_t m = 0; m < a.meshes.size(); ++m) {
        REQUIRE(a.meshes[m].primitives.size() == b.meshes[m].primitives.size());
        for (std::size_t p = 0; p < a.meshes[m].primitives.size(); ++p) {
            INFO("mesh ", m, " primitive ", p);
            const anim::Primitive& pa = a.meshes[m].primitives[p];
            const anim::Primitive& pb = b.meshes[m].primitives[p];
            CHECK(pa.positions == pb.positions);
            CHECK(pa.normals == pb.normals);
            CHECK(pa.tangents == pb.tangents);
            CHECK(pa.uv0 == pb.uv0);
            CHECK(pa.indices == pb.indices);
            CHECK(pa.influences.per_vertex == pb.influences.per_vertex);
            CHECK(pa.influences.joints == pb.influences.joints);
            CHECK(pa.influences.weights == pb.influences.weights);
            REQUIRE(pa.morph_targets.size() == pb.morph_targets.size());
            for (std::size_t t = 0; t < pa.morph_targets.size(); ++t) {
                CHECK(pa.morph_targets[t].positions == pb.morph_targets[t].positions);
                CHECK(pa.morph_targets[t].normals == pb.morph_targets[t].normals);
            }
        }
    }
    // Clips are compared where their keys line up: a variant may carry another export of the
    // animation (the glTF-Embedded CesiumMan has 46 keys to 1.917 s where the others have 48 to
    // 2 s), which is different data, not a decoding difference. Returns whether they lined up.
    REQUIRE(a.clips.size() == b.clips.size());
    for (std::size_t c = 0; c < a.clips.size(); ++c) {
        if (a.clips[c].times.size() != b.clips[c].times.size()) return false;
    }
    for (std::size_t c = 0; c < a.clips.size(); ++c) {
        CHECK(a.clips[c].times == b.clips[c].times);
        CHECK(a.clips[c].values == b.clips[c].values);
    }
    return true;
}

}  // namespace

TEST_CASE("every shared sample model imports without error or warning") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    const std::vector<std::filesystem::path> files = model_files(shared);
    CHECK(files.size() >= 20);
    for (const std::filesystem::path& file : files) {
        INFO(file.string());
        std::vector<std::string> warnings;
        const Result<anim::Model> model = import_quietly(file, warnings);
        REQUIRE_MESSAGE(model.ok(), model.status().message());
        CHECK(warnings.empty());
        CHECK(model->validate().ok());
    }
}

TEST_CASE("the glTF-Binary and glTF-Embedded variants of a shared model hold its glTF's data") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    int compared = 0, binary = 0, embedded = 0, skins = 0, normals = 0, clips_compared = 0;
    for (const std::filesystem::path& gltf : model_files(shared)) {
        if (gltf.parent_path().filename() != "glTF") continue;
        std::vector<std::string> ignored;
        const Result<anim::Model> plain = import_quietly(gltf, ignored);
        REQUIRE(plain.ok());
        const std::filesystem::path model_folder = gltf.parent_path().parent_path();
        const std::filesystem::path variants[] = {
            model_folder / "glTF-Binary" / gltf.filename().replace_extension(".glb"),
            model_folder / "glTF-Embedded" / gltf.filename()};
        for (const std::filesystem::path& variant : variants) {
            if (!std::filesystem::exists(variant)) continue;
            INFO(variant.string());
            const Result<anim::Model> other = import_quietly(variant, ignored);
            REQUIRE(other.ok());
            if (check_same_data(*other, *plain)) {
                ++clips_compared;
            } else {
                MESSAGE(variant.string(), ": another export of the animation, clips not compared");
            }
            ++(variant.extension() == ".glb" ? binary : embedded);
            ++compared;
            skins += !plain->skins.empty();
            normals += !plain->meshes.empty() && !plain->meshes[0].primitives[0].normals.empty();
        }
    }
    CHECK(binary >= 7);
    CHECK(embedded >= 5);
    // The comparisons reach skins (joints, inverse bind matrices) and normals.
    CHECK(skins >= 4);
    CHECK(normals >= 4);
    CHECK(compared == binary + embedded);
    CHECK(clips_compared >= 10);
}

TEST_CASE("a GLB imported from memory equals the same file imported from its path") {
    LATTICESKIN_REQUIRE_SHARED(shared);
    const std::filesystem::path path = shared / "assets/gltf/CesiumMan/glTF-Binary/CesiumMan.glb";
    std::ifstream file(path, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(file)),
                                          std::istreambuf_iterator<char>());
    const test::Imported from_memory = test::import_bytes(bytes, "CesiumMan.glb");
    const Result<anim::Model> from_file = gltf::import_file(path);
    REQUIRE_MESSAGE(from_memory.model.ok(), test::error_of(from_memory));
    REQUIRE(from_file.ok());
    CHECK(from_memory.model->meshes[0].primitives[0].positions ==
          from_file->meshes[0].primitives[0].positions);
    CHECK(from_memory.model->clips[0].values == from_file->clips[0].values);

    // Its texture decodes on demand.
    REQUIRE(from_file->images.size() == 1);
    const Result<gltf::DecodedImage> image = gltf::decode_image(from_file->images[0]);
    REQUIRE_MESSAGE(image.ok(), image.status().message());
    CHECK(image->width == from_file->images[0].width);
    CHECK(image->rgba.size() == std::size_t(image->width) * image->height * 4);
}
