#include "reference.h"
#include "latticeskin/common/memory.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

namespace latticeskin::reference {

namespace {

using Json = nlohmann::json;

Vector<NodeMatrix> read_matrices(const Json& list) {
    Vector<NodeMatrix> result;
    for (const Json& entry : list) {
        NodeMatrix m;
        m.node = entry.at("node").get<std::uint32_t>();
        const Json& values = entry.at("matrix");
        for (int i = 0; i < 16; ++i)
            m.matrix[i / 4][i % 4] = values.at(i).get<double>();
        result.push_back(m);
    }
    return result;
}

}  // namespace

double File::diagonal() const {
    glm::dvec3 low(1e300), high(-1e300);
    if (frames.empty()) return 0.0;
    for (const MeshPositions& mesh : frames.front().meshes) {
        for (const glm::dvec3& p : mesh.positions) {
            low = glm::min(low, p);
            high = glm::max(high, p);
        }
    }
    return glm::length(high - low);
}

Result<File> load(const std::filesystem::path& path) {
    std::ifstream stream(path);
    if (!stream) return io_error(format("%s: cannot open", path.string().c_str()));
    // nlohmann throws on malformed JSON; these are trusted files, but a bad one must still be
    // a clear error rather than an abort.
    try {
        const Json json = Json::parse(stream);
        File file;
        file.path = path;
        file.model = json.at("model").get<std::string>();
        file.anim = json.at("anim").get<int>();
        file.duration = json.at("duration").get<double>();
        for (const Json& time : json.at("times")) {
            Frame& frame = file.frames.emplace_back();
            frame.time = time.at("t").get<double>();
            for (const Json& mesh : time.at("meshes")) {
                MeshPositions& m = frame.meshes.emplace_back();
                m.node = mesh.at("node").get<std::uint32_t>();
                m.mesh = mesh.at("mesh").get<std::uint32_t>();
                m.primitive = mesh.at("primitive").get<std::uint32_t>();
                m.skinned = mesh.at("skinned").get<bool>();
                const Json& p = mesh.at("positions");
                for (std::size_t i = 0; i + 2 < p.size(); i += 3) {
                    m.positions.emplace_back(p[i].get<double>(), p[i + 1].get<double>(),
                                             p[i + 2].get<double>());
                }
            }
            frame.joints = read_matrices(time.at("joints"));
            frame.nodes = read_matrices(time.at("nodes"));
        }
        return file;
    } catch (const std::exception& error) {
        return invalid_data(format("%s: %s", path.string().c_str(), error.what()));
    }
}

Vector<std::filesystem::path> files_in(const std::filesystem::path& folder) {
    Vector<std::filesystem::path> files;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

std::int64_t find_mesh_instance(const anim::Model& model, std::uint32_t node, std::uint32_t mesh) {
    for (std::size_t i = 0; i < model.mesh_instances.size(); ++i) {
        const anim::MeshInstance& candidate = model.mesh_instances[i];
        if (model.skeleton.source_nodes[candidate.joint] == node && candidate.mesh == mesh) {
            return std::int64_t(i);
        }
    }
    return -1;
}

double Deviation::rms() const {
    return count == 0 ? 0.0 : std::sqrt(sum_sq / double(count));
}

void Deviation::add(const Deviation& other) {
    max = std::max(max, other.max);
    sum_sq += other.sum_sq;
    count += other.count;
}

void Deviation::add(std::span<const glm::vec3> positions, std::span<const glm::dvec3> reference,
                    double diagonal) {
    for (std::size_t v = 0; v < positions.size() && v < reference.size(); ++v) {
        const double d = glm::length(glm::dvec3(positions[v]) - reference[v]) / diagonal;
        max = std::max(max, d);
        sum_sq += d * d;
        ++count;
    }
}

Result<Deviation> compare_positions(const File& file, const anim::Model& model,
                                    const PoseFunction& pose, const DeformFunction& deform,
                                    bool skinned_only, const FrameFilter& frames) {
    const double diagonal = file.diagonal();
    if (!(diagonal > 0.0)) return invalid_data(format("%s: no extent", file.path.c_str()));
    Deviation deviation;
    Vector<glm::vec3> positions;
    for (const Frame& frame : file.frames) {
        if (frames && !frames(file, frame)) continue;
        pose(file.anim, frame.time);
        for (const MeshPositions& mesh : frame.meshes) {
            if (skinned_only && !mesh.skinned) continue;
            const std::int64_t instance = find_mesh_instance(model, mesh.node, mesh.mesh);
            if (instance < 0) {
                return invalid_data(format("%s: no instance of mesh %u on node %u",
                                           file.path.c_str(), mesh.mesh, mesh.node));
            }
            positions.resize(mesh.positions.size());
            LATTICESKIN_RETURN_IF_ERROR(deform(std::uint32_t(instance), mesh.primitive, positions));
            deviation.add(positions, mesh.positions, diagonal);
        }
    }
    return deviation;
}

Result<Deviation> lattice_fidelity(character::CharacterInstance& character,
                                   const std::filesystem::path& folder, const FrameFilter& frames) {
    const Vector<std::filesystem::path> files = files_in(folder);
    if (files.empty()) return invalid_argument(format("%s: no reference files", folder.c_str()));
    anim::Animator& animator = character.animation().animator();
    Status pose_status;
    const PoseFunction pose = [&](int clip, double time) {
        if (clip < 0) {
            animator.stop();
        } else if (Status s =
                       animator.play(std::uint32_t(clip), anim::WrapMode::clamp, 1.0f, float(time));
                   !s.ok()) {
            pose_status = s;
        }
        if (Status s = character.evaluate(); !s.ok()) pose_status = s;
    };
    const DeformFunction deform = [&](std::uint32_t mesh_instance, std::uint32_t primitive,
                                      std::span<glm::vec3> positions) {
        LATTICESKIN_RETURN_IF_ERROR(pose_status);
        return character.deform(mesh_instance, primitive, positions);
    };
    Deviation total;
    for (const std::filesystem::path& path : files) {
        Result<File> file = load(path);
        if (!file) return file.status();
        Result<Deviation> d =
            compare_positions(*file, character.asset().model(), pose, deform, true, frames);
        if (!d) return d.status();
        total.add(*d);
    }
    return total;
}

}  // namespace latticeskin::reference
