// Suite "anim": sampling (sequential with cursors vs random access), local-to-model, additive
// blending, two-bone IK, playback events, and the reference CPU skinning path (SIMD vs its
// portable C++ baseline), each measured in this process. Sampling and the pose jobs run on
// CesiumMan from ../shared, or on a generated 60-joint skeleton when ../shared is absent;
// skinning always on 50,000 generated vertices with 4 influences over 60 joints, single thread,
// positions only (and positions + normals).
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <set>

#include "bench.h"
#include "latticeskin/anim/animator.h"
#include "latticeskin/anim/blending.h"
#include "latticeskin/anim/ik.h"
#include "latticeskin/anim/local_to_model.h"
#include "latticeskin/anim/sampling.h"
#include "latticeskin/anim/skinning.h"
#include "latticeskin/gltf/import.h"

namespace latticeskin::bench {

namespace {

// Every figure is the median of many short batches (about a millisecond each): on a loaded
// machine a long batch is rarely left alone for its whole length (100,000-frame batches of
// sampling read three times slower under a load of 15 on two cores), while most short ones are.
constexpr int kBatch = 2000;
constexpr int kRepeats = 61;

// A 60-joint tree (each joint's parent is a random earlier one) with a 2 s clip of 48 LINEAR
// keys on every joint's translation, rotation and scale, like an exported character.
anim::Model generated_model(std::mt19937& random) {
    constexpr std::uint32_t joints = 60;
    constexpr std::uint32_t keys = 48;
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    anim::Model model;
    for (std::uint32_t j = 0; j < joints; ++j) {
        const std::int32_t parent =
            j == 0 ? -1
                   : std::int32_t(std::uniform_int_distribution<std::uint32_t>(0, j - 1)(random));
        anim::Transform rest;
        rest.translation = glm::vec3(unit(random), unit(random), unit(random));
        model.skeleton.add_joint("joint" + std::to_string(j), parent, rest);
    }
    anim::AnimationClip clip;
    clip.name = "generated";
    std::vector<float> times(keys);
    for (std::uint32_t k = 0; k < keys; ++k)
        times[k] = 2.0f * float(k) / float(keys - 1);
    for (std::uint32_t j = 0; j < joints; ++j) {
        std::vector<float> translations;
        std::vector<float> rotations;
        std::vector<float> scales;
        for (std::uint32_t k = 0; k < keys; ++k) {
            for (int c = 0; c < 3; ++c)
                translations.push_back(unit(random));
            const glm::quat q =
                glm::normalize(glm::quat(unit(random), unit(random), unit(random), unit(random)));
            rotations.insert(rotations.end(), {q.x, q.y, q.z, q.w});
            for (int c = 0; c < 3; ++c)
                scales.push_back(1.0f + 0.1f * unit(random));
        }
        clip.add_track(anim::TrackPath::translation, anim::Interpolation::linear, j, 3, times,
                       translations);
        clip.add_track(anim::TrackPath::rotation, anim::Interpolation::linear, j, 4, times,
                       rotations);
        clip.add_track(anim::TrackPath::scale, anim::Interpolation::linear, j, 3, times, scales);
    }
    model.clips.push_back(std::move(clip));
    return model;
}

std::uint32_t animated_joints(const anim::AnimationClip& clip) {
    std::set<std::uint32_t> joints;
    for (const anim::Track& track : clip.tracks) {
        if (track.path != anim::TrackPath::weights) joints.insert(track.target);
    }
    return std::uint32_t(joints.size());
}

void measure_sampling(const anim::Model& model, Json& out) {
    const anim::AnimationClip& clip = model.clips[0];
    const std::uint32_t joints = animated_joints(clip);
    anim::Pose pose = anim::make_rest_pose(model);
    anim::ClipCursor cursor(clip);
    constexpr int frames = kBatch;
    constexpr int repeats = kRepeats;
    const float dt = 1.0f / 60.0f;

    anim::SamplingJob job;
    job.clip = &clip;
    job.cursor = &cursor;
    job.locals = pose.locals;
    job.morph_weights = pose.morph_weights;
    if (!job.validate().ok()) {
        out["skipped"] = "sampling job does not validate";
        return;
    }
    const double sequential = median_seconds(repeats, [&] {
        for (int f = 0; f < frames; ++f) {
            (void)job.run();
            job.time += dt;
            if (job.time > clip.duration) job.time -= clip.duration;
        }
        do_not_optimize(pose.locals[0]);
    });
    std::mt19937 random(7);
    std::vector<float> random_times(4096);
    for (float& t : random_times)
        t = std::uniform_real_distribution<float>(0.0f, clip.duration)(random);
    anim::SamplingJob random_job = job;
    random_job.cursor = nullptr;
    const double random_access = median_seconds(repeats, [&] {
        for (int f = 0; f < frames; ++f) {
            random_job.time = random_times[std::size_t(f) & 4095];
            (void)random_job.run();
        }
        do_not_optimize(pose.locals[0]);
    });
    std::vector<glm::mat4> matrices(model.skeleton.joint_count());
    const anim::LocalToModelJob to_model{model.skeleton.parents, pose.locals, matrices, 0};
    const double local_to_model = median_seconds(repeats, [&] {
        for (int f = 0; f < frames; ++f)
            (void)to_model.run();
        do_not_optimize(matrices[0]);
    });

    out["animated_joints"] = joints;
    out["skeleton_joints"] = model.skeleton.joint_count();
    out["tracks"] = clip.tracks.size();
    out["sample_ns_per_joint"] = sequential / frames / joints * 1e9;
    out["sample_random_ns_per_joint"] = random_access / frames / joints * 1e9;
    out["sample_random_over_sequential"] = random_access / sequential;
    out["local_to_model_ns_per_joint"] =
        local_to_model / frames / model.skeleton.joint_count() * 1e9;
}

// A normal layer and an additive one (weight 0.5, so the delta is slerped) over the whole
// skeleton: the cost of a blend with an additive layer, per skeleton joint.
void measure_additive_blend(const anim::Model& model, Json& out) {
    const anim::AnimationClip& clip = model.clips[0];
    anim::Pose base = anim::make_rest_pose(model);
    anim::Pose pose = base;
    anim::Pose reference = base;
    anim::Pose blended = base;
    const anim::Pose rest = base;
    const float times[] = {0.3f * clip.duration, 0.7f * clip.duration, 0.0f};
    anim::Pose* targets[] = {&base, &pose, &reference};
    for (int i = 0; i < 3; ++i) {
        anim::SamplingJob sample;
        sample.clip = &clip;
        sample.time = times[i];
        sample.locals = targets[i]->locals;
        sample.morph_weights = targets[i]->morph_weights;
        (void)sample.run();
    }
    const anim::BlendLayer layers[] = {{base.locals, base.morph_weights, 1.0f, {}}};
    const anim::AdditiveLayer additive[] = {
        {pose.locals, reference.locals, pose.morph_weights, reference.morph_weights, 0.5f, {}}};
    anim::BlendingJob job;
    job.layers = layers;
    job.additive_layers = additive;
    job.rest = rest.locals;
    job.rest_morph_weights = rest.morph_weights;
    job.locals = blended.locals;
    job.morph_weights = blended.morph_weights;
    if (!job.validate().ok()) {
        out["additive_blend_skipped"] = "blending job does not validate";
        return;
    }
    constexpr int frames = kBatch;
    const double seconds = median_seconds(kRepeats, [&] {
        for (int f = 0; f < frames; ++f)
            (void)job.run();
        do_not_optimize(blended.locals[0]);
    });
    out["additive_blend_ns_per_joint"] = seconds / frames / model.skeleton.joint_count() * 1e9;
}

// Two-bone IK on a three-joint chain (CesiumMan's left leg; in a generated skeleton, the first
// joint with a parent and a grandparent), the target moving each run: ns per solve (the job
// alone; local-to-model after it is local_to_model_ns_per_joint).
void measure_two_bone_ik(const anim::Model& model, Json& out) {
    const anim::Skeleton& skeleton = model.skeleton;
    std::uint32_t end = 0;
    if (const std::optional<std::uint32_t> foot = skeleton.find("leg_joint_L_3")) {
        end = *foot;
    } else {
        while (
            end < skeleton.joint_count() &&
            (skeleton.parents[end] < 0 || skeleton.parents[std::size_t(skeleton.parents[end])] < 0))
            ++end;
    }
    if (end == skeleton.joint_count()) {
        out["two_bone_ik_skipped"] = "no chain of three joints";
        return;
    }
    const auto mid = std::uint32_t(skeleton.parents[end]);
    const auto start = std::uint32_t(skeleton.parents[mid]);
    latticeskin::Vector<anim::Transform> locals = skeleton.rest;
    std::vector<glm::mat4> matrices(skeleton.joint_count());
    (void)anim::LocalToModelJob{skeleton.parents, locals, matrices, 0}.run();
    const glm::vec3 reach_from(matrices[start][3]);
    const glm::vec3 reach_to(matrices[end][3]);
    anim::TwoBoneIkJob ik;
    ik.parents = skeleton.parents;
    ik.model = matrices;
    ik.locals = locals;
    ik.start_joint = start;
    ik.mid_joint = mid;
    ik.end_joint = end;
    ik.pole = {0, 0, 1};
    ik.soft = 0.95f;
    if (!ik.validate().ok()) {
        out["two_bone_ik_skipped"] = "IK job does not validate";
        return;
    }
    constexpr int runs = kBatch;
    const double seconds = median_seconds(kRepeats, [&] {
        for (int r = 0; r < runs; ++r) {
            const float phase = float(r & 1023) / 1024.0f;
            ik.target = reach_from + (0.6f + 0.5f * phase) * (reach_to - reach_from) +
                        glm::vec3(0.0f, 0.05f * phase, 0.0f);
            (void)ik.run();
            locals[start] = skeleton.rest[start];
            locals[mid] = skeleton.rest[mid];
        }
        do_not_optimize(locals[mid]);
    });
    out["two_bone_ik_ns"] = seconds / runs * 1e9;
}

// Four layers of the first clip, with eight markers on it, advanced at 60 Hz (some updates
// cross markers, every one searches them): ns per layer per update.
void measure_events(const anim::Model& source, Json& out) {
    auto model = std::make_shared<anim::Model>(source);
    anim::AnimationClip& clip = model->clips[0];
    clip.markers.clear();
    for (int m = 0; m < 8; ++m)
        clip.add_marker(clip.duration * float(m) / 8.0f, "marker" + std::to_string(m));
    constexpr std::uint32_t layers = 4;
    anim::Animator animator(model, layers);
    for (std::uint32_t l = 0; l < layers; ++l) {
        const anim::ClipLayer layer{0, 0.1f * float(l), 1.0f + 0.25f * float(l),
                                    l % 2 == 0 ? anim::WrapMode::loop : anim::WrapMode::ping_pong,
                                    1.0f};
        if (!animator.add_layer(layer).ok()) {
            out["events_skipped"] = "cannot add the layers";
            return;
        }
    }
    constexpr int updates = kBatch;
    std::size_t events = 0;
    const double seconds = median_seconds(kRepeats, [&] {
        events = 0;
        for (int u = 0; u < updates; ++u) {
            (void)animator.advance(1.0f / 60.0f);
            events += animator.events().size();
        }
    });
    out["events_ns_per_layer"] = seconds / updates / layers * 1e9;
    out["events_per_update"] = double(events) / updates;
}

void measure_skinning(Json& out) {
    constexpr std::size_t vertices = 50000;
    constexpr std::uint32_t joints = 60;
    constexpr std::uint32_t influences = 4;
    std::mt19937 random(11);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    // 64-byte aligned, as an engine keeps them: the kernel loads half a matrix at a time, and
    // from malloc's 16-byte alignment half of those loads would straddle two cache lines
    // (about 20% slower, varying from run to run with the heap's layout).
    struct alignas(64) Matrices {
        std::array<glm::mat4, joints> m;
    };
    const auto storage = std::make_unique<Matrices>();
    std::span<glm::mat4> matrices = storage->m;
    for (glm::mat4& m : matrices) {
        anim::Transform transform;
        transform.translation = glm::vec3(unit(random), unit(random), unit(random));
        transform.rotation =
            glm::normalize(glm::quat(unit(random), unit(random), unit(random), unit(random)));
        m = anim::to_matrix(transform);
    }
    std::vector<glm::vec3> positions(vertices);
    std::vector<glm::vec3> normals(vertices);
    std::vector<std::uint16_t> joint_indices(vertices * influences);
    std::vector<float> weights(vertices * influences);
    for (std::size_t v = 0; v < vertices; ++v) {
        positions[v] = glm::vec3(unit(random), unit(random), unit(random));
        normals[v] = glm::normalize(glm::vec3(unit(random), unit(random), unit(random)) +
                                    glm::vec3(0, 0, 2));
        float sum = 0.0f;
        for (std::uint32_t k = 0; k < influences; ++k) {
            joint_indices[v * influences + k] =
                std::uint16_t(std::uniform_int_distribution<std::uint32_t>(0, joints - 1)(random));
            weights[v * influences + k] = 0.05f + std::abs(unit(random));
            sum += weights[v * influences + k];
        }
        for (std::uint32_t k = 0; k < influences; ++k)
            weights[v * influences + k] /= sum;
    }
    std::vector<glm::vec3> out_positions(vertices);
    std::vector<glm::vec3> out_normals(vertices);
    anim::SkinningJob job;
    job.skinning_matrices = matrices;
    job.influences_per_vertex = influences;
    job.joints = joint_indices;
    job.weights = weights;
    job.positions = positions;
    job.out_positions = out_positions;
    if (!job.validate().ok()) {
        out["skipped"] = "skinning job does not validate";
        return;
    }
    constexpr int repeats = 21;
    const double simd = median_seconds(repeats, [&] { job.run(); });
    const double portable = median_seconds(repeats, [&] { job.run_portable(); });
    job.normals = normals;
    job.out_normals = out_normals;
    const double simd_normals = median_seconds(repeats, [&] { job.run(); });
    do_not_optimize(out_positions[vertices / 2]);

    out["kernels"] = kernels();
    out["lbs_vertices"] = vertices;
    out["lbs_joints"] = joints;
    out["lbs_influences"] = influences;
    out["lbs_vertices_per_s"] = double(vertices) / simd;
    out["lbs_portable_vertices_per_s"] = double(vertices) / portable;
    out["lbs_simd_over_portable"] = portable / simd;
    out["lbs_over_target_150M"] = double(vertices) / simd / 150e6;
    out["lbs_normals_vertices_per_s"] = double(vertices) / simd_normals;
}

}  // namespace

void run_anim_suite(Json& out) {
    std::shared_ptr<const anim::Model> model;
    if (const std::optional<std::filesystem::path> shared = shared_dir()) {
        Result<anim::Model> imported =
            gltf::import_file(*shared / "assets/gltf/CesiumMan/glTF-Binary/CesiumMan.glb");
        if (imported) {
            model = std::make_shared<const anim::Model>(std::move(imported).value());
            out["skeleton"] =
                "CesiumMan (../shared/assets/gltf/CesiumMan/glTF-Binary/CesiumMan.glb)";
        }
    }
    if (!model) {
        std::mt19937 random(3);
        model = std::make_shared<const anim::Model>(generated_model(random));
        out["skeleton"] = "generated 60-joint skeleton (../shared not found)";
    }
    measure_sampling(*model, out);
    out["sample_over_target_20ns"] = out["sample_ns_per_joint"].get<double>() / 20.0;
    out["sample_over_target_10ns"] = out["sample_ns_per_joint"].get<double>() / 10.0;
    measure_additive_blend(*model, out);
    measure_two_bone_ik(*model, out);
    measure_events(*model, out);
    measure_skinning(out);
}

}  // namespace latticeskin::bench
