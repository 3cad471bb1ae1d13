// consumer-strip FILE.bake: bakes the model the consumer test plays (built by the main build
// with latticeskin::offline, not by the consumer project, and without the importer, so the test
// also runs in core-only builds): a quad strip up the y axis (0..2), its lower half on joint
// "root", its upper half on joint "elbow" (bind pose one unit up), and a clip "bend" turning
// the elbow a quarter turn about z in one second. The consumer knows only the closed form:
// at time t the top vertex (0.2, 2, 0) is at (0, 1, 0) + R_z(90° t) (0.2, 1, 0).
#include <cstdio>
#include <memory>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include <latticeskin/anim/model.h>
#include <latticeskin/offline/bake_writer.h>
#include <latticeskin/offline/character_builder.h>

using namespace latticeskin;

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: consumer-strip FILE.bake\n");
        return 2;
    }
    anim::Model model;
    model.skeleton.add_joint("root", -1, anim::Transform{});
    anim::Transform elbow;
    elbow.translation = {0.0f, 1.0f, 0.0f};
    model.skeleton.add_joint("elbow", 0, elbow);
    anim::Primitive primitive;
    primitive.influences.per_vertex = 1;
    for (int row = 0; row <= 8; ++row) {
        for (const float x : {-0.2f, 0.2f}) {
            const float y = 0.25f * float(row);
            primitive.positions.push_back({x, y, 0.0f});
            primitive.normals.push_back({0.0f, 0.0f, 1.0f});
            primitive.influences.joints.push_back(y < 1.0f ? 0 : 1);
            primitive.influences.weights.push_back(1.0f);
        }
        if (row > 0) {
            const auto a = std::uint32_t(2 * row - 2);
            primitive.indices.insert(primitive.indices.end(), {a, a + 1, a + 3, a, a + 3, a + 2});
        }
    }
    primitive.bounds_min = {-0.2f, 0.0f, 0.0f};
    primitive.bounds_max = {0.2f, 2.0f, 0.0f};
    model.meshes.push_back({"strip", {primitive}, {}});
    anim::Skin skin;
    skin.joints = {0, 1};
    skin.inverse_bind_matrices = {glm::mat4(1.0f), glm::mat4(1.0f)};
    skin.inverse_bind_matrices[1][3][1] = -1.0f;  // the elbow's bind pose is one unit up
    model.skins.push_back(skin);
    model.add_mesh_instance(model.skeleton.add_joint("mesh", -1, anim::Transform{}), 0, 0);
    anim::AnimationClip clip;
    clip.name = "bend";
    const float times[] = {0.0f, 1.0f};
    const glm::quat bent = glm::angleAxis(glm::radians(90.0f), glm::vec3(0.0f, 0.0f, 1.0f));
    const float rotations[] = {0.0f, 0.0f, 0.0f, 1.0f, bent.x, bent.y, bent.z, bent.w};
    clip.add_track(anim::TrackPath::rotation, anim::Interpolation::linear, 1, 4, times, rotations);
    model.clips.push_back(clip);
    Result<character::CharacterAsset> asset =
        offline::build_character(std::make_shared<const anim::Model>(std::move(model)));
    const Status status = asset ? offline::save_bake_file(*asset, argv[1]) : Status(asset.status());
    if (!status.ok()) {
        std::fprintf(stderr, "consumer-strip: %s\n", status.message().c_str());
        return 1;
    }
    return 0;
}
