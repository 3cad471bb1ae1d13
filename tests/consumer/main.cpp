// Uses the installed latticeskin::core the way an embedding engine would, built with
// -fno-exceptions: a two-joint model made in code becomes a character (lattice fitted, vertices
// embedded, control points skinned by the joints), one instance is posed, and its lattice path
// follows the closed form.
#include <cmath>
#include <cstdio>
#include <memory>

#include <glm/gtc/quaternion.hpp>

#include <latticeskin/character/character.h>
#include <latticeskin/common/version.h>
#include <latticeskin/offline/character_builder.h>

namespace {

using namespace latticeskin;

// A quad strip up the y axis (0..2), its lower half on joint 0, its upper half on joint 1.
anim::Model strip() {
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
    return model;
}

int fail(const char* what) {
    std::fprintf(stderr, "consumer: %s\n", what);
    return 1;
}

}  // namespace

int main() {
    anim::Model model = strip();
    if (!model.validate().ok()) return fail("the model does not validate");
    Result<character::CharacterAsset> built =
        offline::build_character(std::make_shared<const anim::Model>(std::move(model)));
    if (!built) return fail(built.status().message().c_str());
    const auto asset = std::make_shared<const character::CharacterAsset>(std::move(built).value());
    character::CharacterInstance instance(asset);

    // Bend the elbow a quarter turn about z: the top vertex (0.2, 2, 0) goes to (-1, 1.2, 0).
    instance.animation().pose().locals[1].rotation =
        glm::angleAxis(1.5707963f, glm::vec3(0.0f, 0.0f, 1.0f));
    instance.animation().update_matrices();
    if (!instance.update_from_matrices().ok()) return fail("the controller stack failed");
    std::vector<glm::vec3> positions(18);
    if (!instance.deform(0, 0, positions).ok()) return fail("deform failed");
    const float miss = glm::length(positions[17] - glm::vec3(-1.0f, 1.2f, 0.0f));
    if (!(miss < 0.02f)) return fail("the lattice path does not follow the bend");
    std::printf("consumer: latticeskin %s, %zu control points, top vertex within %.4f\n",
                LATTICESKIN_VERSION_STRING, asset->skin_lattices()[0].lattice.dims().point_count(),
                double(miss));
    return 0;
}
