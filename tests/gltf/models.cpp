#include "models.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

namespace latticeskin::test {

anim::Model bending_arm() {
    anim::Model model;
    model.skeleton.add_joint("root", -1, anim::Transform{});
    anim::Transform elbow;
    elbow.translation = {0, 1, 0};
    model.skeleton.add_joint("elbow", 0, elbow);
    anim::Transform ignored;
    ignored.translation = {5, 0, 0};
    model.skeleton.add_joint("arm", -1, ignored);

    anim::Primitive primitive;
    primitive.positions = {{1, 0, 0}, {1, 2, 0}, {1, 1, 0}};
    primitive.normals = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}};
    primitive.indices = {0, 1, 2};
    primitive.influences.per_vertex = 2;
    primitive.influences.joints = {0, 0, 1, 0, 0, 1};
    primitive.influences.weights = {1, 0, 1, 0, 0.5f, 0.5f};
    primitive.bounds_min = {1, 0, 0};
    primitive.bounds_max = {1, 2, 0};
    anim::Mesh mesh;
    mesh.name = "arm";
    mesh.primitives.push_back(primitive);
    model.meshes.push_back(mesh);

    anim::Skin skin;
    skin.joints = {0, 1};
    skin.inverse_bind_matrices = {glm::mat4(1.0f),
                                  glm::translate(glm::mat4(1.0f), glm::vec3(0, -1, 0))};
    skin.skeleton_root = 0;
    model.skins.push_back(skin);
    model.add_mesh_instance(2, 0, 0);

    anim::AnimationClip clip;
    clip.name = "bend";
    const float times[] = {0.0f, 1.0f};
    const glm::quat end = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
    const float rotations[] = {0, 0, 0, 1, end.x, end.y, end.z, end.w};
    clip.add_track(anim::TrackPath::rotation, anim::Interpolation::linear, 1, 4, times, rotations);
    model.clips.push_back(clip);

    model.scenes.push_back(anim::Scene{"arm scene", {0, 2}});
    model.default_scene = 0;
    return model;
}

ArmPose bending_arm_at(float degrees) {
    const float a = glm::radians(degrees);
    const auto rotate = [a](const glm::vec3& v) {
        return glm::vec3(std::cos(a) * v.x - std::sin(a) * v.y,
                         std::sin(a) * v.x + std::cos(a) * v.y, v.z);
    };
    const glm::vec3 elbow(0, 1, 0);
    ArmPose pose;
    pose.positions = {{1, 0, 0},
                      elbow + rotate({1, 1, 0}),
                      0.5f * glm::vec3(1, 1, 0) + 0.5f * (elbow + rotate({1, 0, 0}))};
    pose.normals = {{1, 0, 0},
                    rotate({1, 0, 0}),
                    glm::normalize(0.5f * glm::vec3(1, 0, 0) + 0.5f * rotate({1, 0, 0}))};
    return pose;
}

latticeskin::Vector<std::uint8_t> two_pixel_png() {
    return {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d,
            0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x01,
            0x08, 0x06, 0x00, 0x00, 0x00, 0xf4, 0x22, 0x7f, 0x8a, 0x00, 0x00, 0x00,
            0x0e, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xf8, 0xcf, 0xc0, 0xf0,
            0x1f, 0x04, 0x01, 0x10, 0xf8, 0x03, 0xfd, 0x4e, 0x95, 0xc1, 0x6f, 0x00,
            0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
}

anim::Model everything_model() {
    anim::Model model;
    // Joints in the order the importer rebuilds (depth first from the roots, in node order).
    anim::Transform hips;
    hips.translation = {0, 1, 0};
    hips.rotation = glm::normalize(glm::quat(0.9f, 0.1f, 0.2f, 0.3f));
    model.skeleton.add_joint("hips", -1, hips);
    anim::Transform spine;
    spine.translation = {0, 0.5f, 0};
    spine.scale = {1, 2, 1};
    model.skeleton.add_joint("spine", 0, spine);
    model.skeleton.add_joint("", 1, anim::Transform{});
    model.skeleton.add_joint("leg", 0, anim::Transform{});
    model.skeleton.add_joint("body", -1, anim::Transform{});
    model.skeleton.add_joint("prop", -1, anim::Transform{});

    anim::Image image;
    image.name = "pixels";
    image.mime_type = "image/png";
    image.encoded = two_pixel_png();
    image.width = 2;
    image.height = 1;
    image.channels = 4;
    model.images.push_back(image);
    anim::Texture texture;
    texture.image = 0;
    texture.wrap_s = anim::TextureWrap::clamp_to_edge;
    texture.mag_filter = anim::TextureFilter::nearest;
    texture.min_filter = anim::TextureFilter::linear_mipmap_linear;
    model.textures.push_back(texture);
    anim::Material material;
    material.name = "skin";
    material.base_color_factor = {0.5f, 0.25f, 1.0f, 0.75f};
    material.base_color_texture = 0;
    material.base_color_texcoord = 1;
    material.emissive_factor = {0.25f, 0.5f, 0.125f};
    material.emissive_texture = 0;
    material.alpha_mode = anim::AlphaMode::mask;
    material.alpha_cutoff = 0.375f;
    material.double_sided = true;
    model.materials.push_back(material);

    anim::Mesh body;
    body.name = "body";
    body.default_weights = {0.25f, 0.0f};
    for (int p = 0; p < 2; ++p) {
        anim::Primitive primitive;
        const float offset = float(p);
        primitive.positions = {
            {offset, 0, 0}, {offset + 1, 0, 0}, {offset, 1, 0}, {offset + 1, 1, 0.5f}};
        primitive.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0.6f, 0.8f}, {0, 0, 1}};
        primitive.tangents = {{1, 0, 0, 1}, {1, 0, 0, 1}, {1, 0, 0, -1}, {1, 0, 0, 1}};
        primitive.uv0 = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
        primitive.uv1 = {{0.5f, 0.5f}, {1, 0.5f}, {0.5f, 1}, {1, 1}};
        primitive.colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 0.5f}, {1, 1, 1, 1}};
        primitive.indices = {0, 1, 2, 2, 1, 3};
        primitive.material = 0;
        anim::MorphTarget raise;
        raise.positions = {{0, 0, 1}, {0, 0, 1}, {0, 0, 0}, {0, 0, 0}};
        raise.normals = {{0, 0.1f, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
        anim::MorphTarget widen;
        widen.positions = {{-1, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {1, 0, 0}};
        primitive.morph_targets = {raise, widen};
        primitive.influences.per_vertex = 6;
        for (int v = 0; v < 4; ++v) {
            const float weights[6] = {0.3f, 0.2f, 0.2f, 0.1f, 0.1f, 0.1f};
            for (int k = 0; k < 6; ++k) {
                primitive.influences.joints.push_back(std::uint16_t((v + k) % 4));
                primitive.influences.weights.push_back(weights[k]);
            }
        }
        primitive.bounds_min = {offset, 0, 0};
        primitive.bounds_max = {offset + 1, 1, 0.5f};
        body.primitives.push_back(primitive);
    }
    model.meshes.push_back(body);

    anim::Mesh prop;
    prop.name = "prop";
    anim::Primitive lines;
    lines.topology = anim::Topology::lines;
    lines.positions = {{0, 0, 0}, {0, 0, 2}, {0, 2, 0}};
    lines.indices = {0, 1, 1, 2};
    lines.bounds_max = {0, 2, 2};
    prop.primitives.push_back(lines);
    model.meshes.push_back(prop);

    anim::Skin skin;
    skin.name = "rig";
    skin.joints = {0, 1, 2, 3};
    for (int j = 0; j < 4; ++j) {
        skin.inverse_bind_matrices.push_back(
            glm::translate(glm::mat4(1.0f), glm::vec3(0, -0.5f * float(j), 0)));
    }
    skin.skeleton_root = 0;
    model.skins.push_back(skin);
    model.add_mesh_instance(4, 0, 0);
    model.add_mesh_instance(5, 1, -1);
    model.rest_morph_weights[0] = 0.5f;  // the node overrides the mesh's default

    anim::AnimationClip walk;
    walk.name = "walk";
    const float times[] = {0.0f, 0.5f, 1.5f};
    const float translations[] = {0, 1, 0, 0, 1.2f, 0, 0, 1, 0.3f};
    walk.add_track(anim::TrackPath::translation, anim::Interpolation::linear, 0, 3, times,
                   translations);
    const glm::quat q = glm::normalize(glm::quat(0.7f, 0.7f, 0.1f, 0.0f));
    const float rotations[] = {0, 0, 0, 1, q.x, q.y, q.z, q.w, 0, 0, 0, 1};
    walk.add_track(anim::TrackPath::rotation, anim::Interpolation::step, 1, 4, times, rotations);
    const float cubic_times[] = {0.0f, 2.0f};
    const float scales[] = {0, 0, 0, 1, 1, 1, 0.5f, 0, 0, 0, 0.5f, 0, 2, 2, 2, 0, 0, 0};
    walk.add_track(anim::TrackPath::scale, anim::Interpolation::cubic_spline, 2, 3, cubic_times,
                   scales);
    const float weights[] = {0, 1, 1, 0, 0.5f, 0.5f};
    walk.add_track(anim::TrackPath::weights, anim::Interpolation::linear, 0, 2, times, weights);
    model.clips.push_back(walk);
    anim::AnimationClip empty;
    empty.name = "empty";
    model.clips.push_back(empty);

    model.scenes.push_back(anim::Scene{"main", {0, 4, 5}});
    model.default_scene = 0;
    return model;
}

}  // namespace latticeskin::test
