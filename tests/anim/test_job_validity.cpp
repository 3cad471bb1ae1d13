// The per-frame contract of every anim job: validate() finds each invalid input; run() refuses
// (false, outputs untouched) every one it can check cheaply: sizes, indices, non-finite
// scalars. What only validate() checks (O(n) scans: joint indices, masks, the chain's
// ancestry) is listed apart and never run.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <latticeskin/anim/blending.h>
#include <latticeskin/anim/ik.h>
#include <latticeskin/anim/local_to_model.h>
#include <latticeskin/anim/sampling.h>
#include <latticeskin/anim/skinning.h>

using namespace latticeskin::anim;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

template <class Job>
struct Case {
    const char* name;
    std::function<void(Job&)> spoil;
};

// Each case spoils a valid job: validate() must fail; with `run_refuses`, run() must return
// false and leave the outputs (snapshot() before and after) as they were.
template <class Job, class Snapshot>
void check_cases(const std::function<Job()>& valid, const Snapshot& snapshot,
                 std::initializer_list<Case<Job>> cases, bool run_refuses) {
    {
        Job job = valid();
        REQUIRE(job.validate().ok());
    }
    for (const Case<Job>& c : cases) {
        CAPTURE(std::string(c.name));
        Job job = valid();
        c.spoil(job);
        const latticeskin::Status status = job.validate();
        CHECK_FALSE(status.ok());
        CHECK_FALSE(status.message().empty());
        if (!run_refuses) continue;
        const auto before = snapshot();
        CHECK_FALSE(job.run());
        CHECK(snapshot() == before);
    }
}

std::vector<float> flatten(std::span<const Transform> locals) {
    std::vector<float> out;
    for (const Transform& t : locals) {
        out.insert(out.end(),
                   {t.translation.x, t.translation.y, t.translation.z, t.rotation.x, t.rotation.y,
                    t.rotation.z, t.rotation.w, t.scale.x, t.scale.y, t.scale.z});
    }
    return out;
}

std::vector<float> flatten(std::span<const glm::vec3> points) {
    std::vector<float> out;
    for (const glm::vec3& p : points)
        out.insert(out.end(), {p.x, p.y, p.z});
    return out;
}

std::vector<Transform> sentinel_locals(std::size_t n) {
    Transform t;
    t.translation = glm::vec3(42.0f);
    return std::vector<Transform>(n, t);
}

}  // namespace

TEST_CASE("job validity: SamplingJob") {
    AnimationClip clip;
    const float times[] = {0.0f, 1.0f};
    const float translations[] = {0, 0, 0, 1, 2, 3};
    const float weights[] = {0, 1, 1, 0};
    clip.add_track(TrackPath::translation, Interpolation::linear, 1, 3, times, translations);
    clip.add_track(TrackPath::weights, Interpolation::linear, 0, 2, times, weights);
    ClipCursor cursor(clip);
    ClipCursor no_hints(std::size_t(0));
    std::vector<Transform> locals = sentinel_locals(2);
    std::vector<float> morph(2, 42.0f);
    const auto valid = [&] {
        SamplingJob job;
        job.clip = &clip;
        job.time = 0.5f;
        job.cursor = &cursor;
        job.locals = locals;
        job.morph_weights = morph;
        return job;
    };
    const auto snapshot = [&] {
        std::vector<float> all = flatten(locals);
        all.insert(all.end(), morph.begin(), morph.end());
        return all;
    };
    check_cases<SamplingJob>(
        valid, snapshot,
        {{"no clip", [](SamplingJob& j) { j.clip = nullptr; }},
         {"time NaN", [](SamplingJob& j) { j.time = kNaN; }},
         {"time infinite", [](SamplingJob& j) { j.time = std::numeric_limits<float>::infinity(); }},
         {"locals too few", [](SamplingJob& j) { j.locals = j.locals.first(1); }},
         {"morph weights too few",
          [](SamplingJob& j) { j.morph_weights = j.morph_weights.first(1); }},
         {"cursor too small", [&](SamplingJob& j) { j.cursor = &no_hints; }}},
        true);
    // A layout that reads past the clip's values (say, a clip edited by hand): validate() only.
    AnimationClip broken = clip;
    broken.layout.translations[0].first_value = 1000;
    check_cases<SamplingJob>(
        valid, snapshot, {{"layout past the values", [&](SamplingJob& j) { j.clip = &broken; }}},
        false);
}

TEST_CASE("job validity: BlendingJob") {
    const std::vector<Transform> rest(3), pose(3), two(2);
    const std::vector<float> rest_weights(1, 0.0f), pose_weights(1, 0.5f), no_weights;
    std::vector<Transform> out = sentinel_locals(3);
    std::vector<float> out_weights(1, 42.0f);
    std::vector<BlendLayer> layers;
    std::vector<AdditiveLayer> additive;
    const std::vector<float> mask{1, 0.5f, 0}, short_mask{1, 1}, bad_mask{1, 1.5f, 0},
        nan_mask{1, kNaN, 0};
    std::vector<Transform> zero_scale(3);
    zero_scale[1].scale = glm::vec3(0.0f);
    const auto valid = [&] {
        layers = {{pose, pose_weights, 1.0f, mask}};
        additive = {{pose, rest, pose_weights, rest_weights, 0.5f, {}}};
        BlendingJob job;
        job.layers = layers;
        job.additive_layers = additive;
        job.rest = rest;
        job.rest_morph_weights = rest_weights;
        job.locals = out;
        job.morph_weights = out_weights;
        return job;
    };
    const auto snapshot = [&] {
        std::vector<float> all = flatten(out);
        all.insert(all.end(), out_weights.begin(), out_weights.end());
        return all;
    };
    check_cases<BlendingJob>(
        valid, snapshot,
        {{"output joints", [&](BlendingJob& j) { j.locals = std::span(out).first(2); }},
         {"output morph weights", [&](BlendingJob& j) { j.morph_weights = {}; }},
         {"layer joints", [&](BlendingJob&) { layers[0].locals = two; }},
         {"layer morph weights", [&](BlendingJob&) { layers[0].morph_weights = no_weights; }},
         {"mask size", [&](BlendingJob&) { layers[0].joint_weights = short_mask; }},
         {"additive joints", [&](BlendingJob&) { additive[0].locals = two; }},
         {"additive reference joints", [&](BlendingJob&) { additive[0].reference = two; }},
         {"additive morph weights",
          [&](BlendingJob&) { additive[0].reference_morph_weights = no_weights; }},
         {"additive mask size", [&](BlendingJob&) { additive[0].joint_weights = short_mask; }},
         {"weight NaN", [&](BlendingJob&) { layers[0].weight = kNaN; }},
         {"weight negative", [&](BlendingJob&) { layers[0].weight = -1.0f; }},
         {"additive weight above 1", [&](BlendingJob&) { additive[0].weight = 1.5f; }},
         {"additive weight NaN", [&](BlendingJob&) { additive[0].weight = kNaN; }}},
        true);
    check_cases<BlendingJob>(
        valid, snapshot,
        {{"mask above 1", [&](BlendingJob&) { layers[0].joint_weights = bad_mask; }},
         {"mask NaN", [&](BlendingJob&) { layers[0].joint_weights = nan_mask; }},
         {"additive reference scale zero",
          [&](BlendingJob&) { additive[0].reference = zero_scale; }},
         {"output is a layer's input", [&](BlendingJob& j) { layers[0].locals = j.locals; }}},
        false);
}

TEST_CASE("job validity: LocalToModelJob") {
    const std::vector<std::int32_t> parents{-1, 0, 1};
    const std::vector<std::int32_t> bad_parents{-1, 2, 1};
    std::vector<Transform> locals(3);
    std::vector<Transform> unnormalised(3);
    unnormalised[1].rotation = glm::quat(2, 0, 0, 0);
    std::vector<glm::mat4> model(3, glm::mat4(42.0f));
    const auto valid = [&] { return LocalToModelJob{parents, locals, model, 0}; };
    const auto snapshot = [&] {
        std::vector<float> all;
        for (const glm::mat4& m : model)
            all.push_back(m[0][0]);
        return all;
    };
    check_cases<LocalToModelJob>(
        valid, snapshot,
        {{"locals", [&](LocalToModelJob& j) { j.locals = std::span(locals).first(2); }},
         {"model", [&](LocalToModelJob& j) { j.model = std::span(model).first(2); }},
         {"from past the end", [](LocalToModelJob& j) { j.from = 4; }}},
        true);
    // A parent after its child: validate() says so; run() stops there (joints before it written).
    LocalToModelJob after = valid();
    after.parents = bad_parents;
    CHECK_FALSE(after.validate().ok());
    CHECK_FALSE(after.run());
    check_cases<LocalToModelJob>(
        valid, snapshot,
        {{"rotation not unit", [&](LocalToModelJob& j) { j.locals = unnormalised; }}}, false);
}

TEST_CASE("job validity: TwoBoneIkJob") {
    const std::vector<std::int32_t> parents{-1, 0, 1, 2};
    std::vector<glm::mat4> model(4);
    for (int j = 0; j < 4; ++j)
        model[std::size_t(j)] = glm::translate(glm::mat4(1.0f), glm::vec3(0, float(j), 0));
    std::vector<Transform> locals = sentinel_locals(4);
    const std::vector<std::int32_t> siblings{-1, 0, 0, 2};
    const auto valid = [&] {
        TwoBoneIkJob job;
        job.parents = parents;
        job.model = model;
        job.locals = locals;
        job.start_joint = 1;
        job.mid_joint = 2;
        job.end_joint = 3;
        job.target = {1, 1, 0};
        return job;
    };
    const auto snapshot = [&] { return flatten(locals); };
    check_cases<TwoBoneIkJob>(
        valid, snapshot,
        {{"locals", [&](TwoBoneIkJob& j) { j.locals = std::span(locals).first(3); }},
         {"start out of range", [](TwoBoneIkJob& j) { j.start_joint = 4; }},
         {"mid out of range", [](TwoBoneIkJob& j) { j.mid_joint = 9; }},
         {"end out of range", [](TwoBoneIkJob& j) { j.end_joint = 4; }},
         {"target NaN", [](TwoBoneIkJob& j) { j.target.y = kNaN; }},
         {"pole NaN", [](TwoBoneIkJob& j) { j.pole.x = kNaN; }},
         {"mid axis zero", [](TwoBoneIkJob& j) { j.mid_axis = glm::vec3(0.0f); }},
         {"weight above 1", [](TwoBoneIkJob& j) { j.weight = 1.5f; }},
         {"weight NaN", [](TwoBoneIkJob& j) { j.weight = kNaN; }},
         {"soft zero", [](TwoBoneIkJob& j) { j.soft = 0.0f; }},
         {"soft above 1", [](TwoBoneIkJob& j) { j.soft = 1.5f; }}},
        true);
    check_cases<TwoBoneIkJob>(
        valid, snapshot,
        {{"parents size", [&](TwoBoneIkJob& j) { j.parents = std::span(parents).first(2); }},
         {"mid not under start", [&](TwoBoneIkJob& j) { j.parents = siblings; }},
         {"end not under mid", [](TwoBoneIkJob& j) { j.end_joint = 1; }}},
        false);
}

TEST_CASE("job validity: AimJob") {
    const std::vector<std::int32_t> parents{-1, 0, 1};
    std::vector<glm::mat4> model(3, glm::mat4(1.0f));
    std::vector<Transform> locals = sentinel_locals(3);
    const std::vector<std::uint32_t> chain{1, 2}, reversed{2, 1}, out_of_range{1, 3},
        too_long(kMaxAimChain + 1, 1u);
    const auto valid = [&] {
        AimJob job;
        job.parents = parents;
        job.model = model;
        job.locals = locals;
        job.chain = chain;
        job.target = {0, 0, 5};
        return job;
    };
    const auto snapshot = [&] { return flatten(locals); };
    check_cases<AimJob>(valid, snapshot,
                        {{"locals", [&](AimJob& j) { j.locals = std::span(locals).first(2); }},
                         {"empty chain", [](AimJob& j) { j.chain = {}; }},
                         {"chain too long", [&](AimJob& j) { j.chain = too_long; }},
                         {"chain out of range", [&](AimJob& j) { j.chain = out_of_range; }},
                         {"target NaN", [](AimJob& j) { j.target.z = kNaN; }},
                         {"forward zero", [](AimJob& j) { j.forward = glm::vec3(0.0f); }},
                         {"up NaN", [](AimJob& j) { j.up.x = kNaN; }},
                         {"offset NaN", [](AimJob& j) { j.offset.x = kNaN; }},
                         {"pole NaN", [](AimJob& j) { j.pole.x = kNaN; }},
                         {"weight negative", [](AimJob& j) { j.weight = -0.5f; }},
                         {"share zero", [](AimJob& j) { j.chain_share = 0.0f; }}},
                        true);
    check_cases<AimJob>(
        valid, snapshot,
        {{"parents size", [&](AimJob& j) { j.parents = std::span(parents).first(1); }},
         {"chain not root-most first", [&](AimJob& j) { j.chain = reversed; }}},
        false);
}

TEST_CASE("job validity: SkinningJob, its portable path too") {
    const std::vector<glm::mat4> matrices(2, glm::mat4(1.0f));
    const std::vector<std::uint16_t> joints{0, 1, 1, 0};
    const std::vector<std::uint16_t> past{0, 2, 1, 0};
    const std::vector<float> weights{0.5f, 0.5f, 1, 0};
    const std::vector<glm::vec3> positions(2, glm::vec3(1.0f)), normals(2, glm::vec3(0, 0, 1));
    std::vector<glm::vec3> out(2, glm::vec3(42.0f)), out_normals(2, glm::vec3(42.0f));
    const auto valid = [&] {
        SkinningJob job;
        job.skinning_matrices = matrices;
        job.influences_per_vertex = 2;
        job.joints = joints;
        job.weights = weights;
        job.positions = positions;
        job.normals = normals;
        job.out_positions = out;
        job.out_normals = out_normals;
        return job;
    };
    const auto snapshot = [&] {
        std::vector<float> all = flatten(out);
        const std::vector<float> n = flatten(out_normals);
        all.insert(all.end(), n.begin(), n.end());
        return all;
    };
    const std::initializer_list<Case<SkinningJob>> sizes = {
        {"no influences", [](SkinningJob& j) { j.influences_per_vertex = 0; }},
        {"influences per vertex", [](SkinningJob& j) { j.influences_per_vertex = 3; }},
        {"joints", [&](SkinningJob& j) { j.joints = std::span(joints).first(3); }},
        {"weights", [&](SkinningJob& j) { j.weights = std::span(weights).first(2); }},
        {"out positions", [&](SkinningJob& j) { j.out_positions = std::span(out).first(1); }},
        {"out normals", [&](SkinningJob& j) { j.out_normals = {}; }},
        {"normals", [&](SkinningJob& j) { j.normals = std::span(normals).first(1); }},
        {"no matrices", [](SkinningJob& j) { j.skinning_matrices = {}; }}};
    check_cases<SkinningJob>(valid, snapshot, sizes, true);
    for (const Case<SkinningJob>& c : sizes) {
        CAPTURE(std::string(c.name));
        SkinningJob job = valid();
        c.spoil(job);
        const auto before = snapshot();
        CHECK_FALSE(job.run_portable());
        CHECK(snapshot() == before);
    }
    check_cases<SkinningJob>(
        valid, snapshot,
        {{"joint index past the matrices", [&](SkinningJob& j) { j.joints = past; }}}, false);
}

TEST_CASE("job validity: SkinningMatricesJob") {
    Skin skin;
    skin.joints = {1, 0};
    skin.inverse_bind_matrices = {glm::mat4(1.0f), glm::mat4(1.0f)};
    Skin short_binds = skin;
    short_binds.inverse_bind_matrices.pop_back();
    Skin past = skin;
    past.joints[1] = 2;
    const std::vector<glm::mat4> model(2, glm::mat4(2.0f));
    std::vector<glm::mat4> out(2, glm::mat4(42.0f));
    const auto valid = [&] { return SkinningMatricesJob{&skin, model, out}; };
    const auto snapshot = [&] {
        std::vector<float> all;
        for (const glm::mat4& m : out)
            all.push_back(m[0][0]);
        return all;
    };
    check_cases<SkinningMatricesJob>(
        valid, snapshot,
        {{"no skin", [](SkinningMatricesJob& j) { j.skin = nullptr; }},
         {"outputs", [&](SkinningMatricesJob& j) { j.out = std::span(out).first(1); }},
         {"inverse binds", [&](SkinningMatricesJob& j) { j.skin = &short_binds; }},
         {"joint past the model", [&](SkinningMatricesJob& j) { j.skin = &past; }}},
        true);
}

TEST_CASE("job validity: MorphJob") {
    MorphTarget target;
    target.positions = {{1, 0, 0}, {0, 1, 0}};
    MorphTarget short_target;
    short_target.positions = {{1, 0, 0}};
    const std::vector<MorphTarget> targets{target};
    const std::vector<MorphTarget> short_targets{short_target};
    const std::vector<float> weights{0.5f};
    const std::vector<glm::vec3> positions(2), normals(2, glm::vec3(0, 0, 1));
    std::vector<glm::vec3> out(2, glm::vec3(42.0f)), out_normals(2, glm::vec3(42.0f));
    const auto valid = [&] {
        return MorphJob{targets, weights, positions, normals, out, out_normals};
    };
    const auto snapshot = [&] {
        std::vector<float> all = flatten(out);
        const std::vector<float> n = flatten(out_normals);
        all.insert(all.end(), n.begin(), n.end());
        return all;
    };
    check_cases<MorphJob>(
        valid, snapshot,
        {{"weights", [](MorphJob& j) { j.weights = {}; }},
         {"out positions", [&](MorphJob& j) { j.out_positions = std::span(out).first(1); }},
         {"out normals", [&](MorphJob& j) { j.out_normals = {}; }},
         {"normals", [&](MorphJob& j) { j.normals = std::span(normals).first(1); }},
         {"target deltas", [&](MorphJob& j) { j.targets = short_targets; }}},
        true);
}
