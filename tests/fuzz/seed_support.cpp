#include "seed_support.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include <latticeskin/gltf/import.h>

#include "models.h"
#include "raw_gltf.h"

namespace latticeskin::fuzz {

namespace {

constexpr int kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123, kFloat = 5126;

std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
    std::ifstream stream(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
}

std::vector<std::uint8_t> in_container(const test::RawGltf& raw, gltf::Container container) {
    return container == gltf::Container::glb ? raw.glb() : raw.gltf();
}

// Hand-written documents for the features the writer never produces.
std::vector<Seed> raw_seeds(gltf::Container container) {
    std::vector<Seed> seeds;
    const auto add = [&](const char* name, const test::RawGltf& raw) {
        seeds.push_back({name, in_container(raw, container)});
    };
    {
        // A sparse accessor over a buffer view, and one without.
        test::RawGltf raw = test::triangle();
        const std::vector<std::uint8_t> indices = {1};
        const std::vector<float> values = {2, 2, 0};
        const nlohmann::json sparse = {
            {"count", 1},
            {"indices", {{"bufferView", raw.view(indices)}, {"componentType", kUnsignedByte}}},
            {"values", {{"bufferView", raw.view(values)}}}};
        raw.json["accessors"][0]["sparse"] = sparse;
        const int normals = raw.accessor(-1, kFloat, 3, "VEC3", {{"sparse", sparse}});
        raw.json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = normals;
        add("raw-sparse", raw);
    }
    {
        // A strip and a fan over quantized (KHR_mesh_quantization) positions with indices.
        test::RawGltf raw;
        const std::vector<std::int16_t> positions = {0, 0, 0,   0,   100, 0, 0,  0,   0, 100,
                                                     0, 0, 100, 100, 0,   0, 50, 150, 0, 0};
        const int view = raw.view(positions, 8);
        const int accessor = raw.accessor(view, kShort, 5, "VEC3");
        const std::vector<std::uint16_t> indices = {0, 1, 2, 3, 4};
        const int index = raw.accessor(raw.view(indices), kUnsignedShort, 5, "SCALAR");
        raw.json["extensionsUsed"] = {"KHR_mesh_quantization"};
        raw.json["extensionsRequired"] = {"KHR_mesh_quantization"};
        raw.mesh_node({{"POSITION", accessor}}, index, 5);
        nlohmann::json fan = raw.json["meshes"][0]["primitives"][0];
        fan["mode"] = 6;
        raw.json["meshes"][0]["primitives"].push_back(fan);
        add("raw-strip-fan", raw);
    }
    {
        // Normalized unsigned byte weights over two sets, a skin without inverseBindMatrices, a
        // joint with a node matrix, and a channel without target.node.
        test::RawGltf raw = test::triangle();
        const std::vector<std::uint8_t> joints = {0, 1, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0};
        const std::vector<std::uint8_t> weights = {128, 127, 0, 0, 255, 0, 0, 0, 200, 55, 0, 0};
        auto& attributes = raw.json["meshes"][0]["primitives"][0]["attributes"];
        attributes["JOINTS_0"] = raw.accessor(raw.view(joints), kUnsignedByte, 3, "VEC4");
        attributes["WEIGHTS_0"] =
            raw.accessor(raw.view(weights), kUnsignedByte, 3, "VEC4", {{"normalized", true}});
        attributes["JOINTS_1"] = attributes["JOINTS_0"];
        attributes["WEIGHTS_1"] = attributes["WEIGHTS_0"];
        raw.json["nodes"][0]["skin"] = 0;
        raw.json["nodes"].push_back({{"children", {2}}});
        raw.json["nodes"].push_back(
            {{"matrix", {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 2, 0, 1}}});
        raw.json["scenes"][0]["nodes"] = {0, 1};
        raw.json["skins"] = {{{"joints", {1, 2}}, {"skeleton", 1}}};
        const std::vector<float> times = {0, 1};
        const std::vector<float> rotations = {0, 0, 0, 1, 0, 0, 0.7071f, 0.7071f};
        const int input =
            raw.accessor(raw.view(times), kFloat, 2, "SCALAR", {{"min", {0}}, {"max", {1}}});
        const int output = raw.accessor(raw.view(rotations), kFloat, 2, "VEC4");
        raw.animate(input, output, 2, "rotation");
        raw.json["animations"][0]["channels"].push_back(
            {{"sampler", 0}, {"target", {{"path", "rotation"}}}});
        add("raw-skin", raw);
    }
    return seeds;
}

bool is_gltf_file(const std::filesystem::path& path) {
    return path.extension() == ".gltf" || path.extension() == ".glb";
}

void add_shared_seeds(gltf::Container container, const std::filesystem::path& assets,
                      std::vector<Seed>& seeds) {
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(assets)) {
        if (entry.is_regular_file() && is_gltf_file(entry.path())) files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    const char* extension = container == gltf::Container::glb ? ".glb" : ".gltf";
    for (const std::filesystem::path& file : files) {
        const std::string name = "shared-" + file.parent_path().parent_path().filename().string() +
                                 "-" + file.parent_path().filename().string() + extension;
        std::vector<std::uint8_t> bytes = read_file(file);
        // As they are when self-contained and in this container; otherwise rewritten.
        const bool self_contained = gltf::import_memory(bytes, "seed").ok();
        if (file.extension() != extension || !self_contained) {
            const Result<anim::Model> model = gltf::import_file(file);
            if (!model) continue;
            const Result<Vector<std::uint8_t>> written = gltf::write_model(*model, container);
            if (!written) continue;
            bytes.assign(written->begin(), written->end());
        }
        if (bytes.size() <= max_seed_bytes) seeds.push_back({name, std::move(bytes)});
    }
}

}  // namespace

std::vector<Seed> gltf_seeds(gltf::Container container,
                             const std::optional<std::filesystem::path>& shared_dir) {
    std::vector<Seed> seeds;
    const char* extension = container == gltf::Container::glb ? ".glb" : ".gltf";
    const std::pair<const char*, anim::Model> models[] = {{"arm", test::bending_arm()},
                                                          {"everything", test::everything_model()}};
    for (const auto& [name, model] : models) {
        const Result<Vector<std::uint8_t>> written = gltf::write_model(model, container);
        if (written) seeds.push_back(make_seed(std::string(name) + extension, *written));
    }
    for (Seed& seed : raw_seeds(container)) {
        seed.name += extension;
        seeds.push_back(std::move(seed));
    }
    if (shared_dir && std::filesystem::is_directory(*shared_dir / "assets" / "gltf"))
        add_shared_seeds(container, *shared_dir / "assets" / "gltf", seeds);
    return seeds;
}

int run_seed_generator(int argc, char** argv, SeedMaker make_seeds) {
    if (argc < 2 || argc > 3) {
        std::fprintf(stderr, "usage: %s OUT_DIR [SHARED_DIR]\n", argv[0]);
        return 2;
    }
    const std::filesystem::path out = argv[1];
    std::optional<std::filesystem::path> shared;
    if (argc == 3) shared = argv[2];
    if (const char* env = std::getenv("LATTICESKIN_SHARED_DIR")) shared = env;
    if (shared && !std::filesystem::is_directory(*shared)) shared.reset();

    std::error_code error;
    std::filesystem::remove_all(out, error);
    std::filesystem::create_directories(out);
    const std::vector<Seed> seeds = make_seeds(shared);
    for (const Seed& seed : seeds) {
        std::ofstream file(out / seed.name, std::ios::binary);
        file.write(reinterpret_cast<const char*>(seed.bytes.data()),
                   std::streamsize(seed.bytes.size()));
        if (!file) {
            std::fprintf(stderr, "%s: cannot write\n", (out / seed.name).string().c_str());
            return 1;
        }
    }
    std::printf("%zu seeds in %s%s\n", seeds.size(), out.string().c_str(),
                shared ? "" : " (no shared sample models)");
    return seeds.empty() ? 1 : 0;
}

}  // namespace latticeskin::fuzz
