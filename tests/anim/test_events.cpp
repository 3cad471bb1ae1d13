// Events: markers crossed in either direction, at any speed, several per update, none missed or
// doubled at a loop boundary, ping-pong turns; checked against counts worked out on the
// unwrapped timeline.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <latticeskin/anim/animator.h>

using namespace latticeskin::anim;

namespace {

// One joint, one clip of 1 s with markers at 0 ("start"), 0.25 ("a"), 0.5 ("b") and 1 ("end").
std::shared_ptr<const Model> marked_model() {
    auto model = std::make_shared<Model>();
    model->skeleton.add_joint("joint", -1, Transform{});
    AnimationClip clip;
    const float times[] = {0.0f, 1.0f};
    const float values[] = {0, 0, 0, 1, 0, 0};
    clip.add_track(TrackPath::translation, Interpolation::linear, 0, 3, times, values);
    clip.add_marker(0.5f, "b");
    clip.add_marker(1.0f, "end");
    clip.add_marker(0.0f, "start");
    clip.add_marker(0.25f, "a");
    model->clips.push_back(std::move(clip));
    REQUIRE(model->validate().ok());
    return model;
}

// The events of the last update as "a b looped ...".
std::string describe(const Animator& animator, const Model& model) {
    std::string text;
    for (const Event& event : animator.events()) {
        if (!text.empty()) text += ' ';
        text += event.type == EventType::marker
                    ? std::string(model.clips[event.clip].markers[event.marker].name)
                    : std::string(to_string(event.type));
    }
    return text;
}

std::string step(Animator& animator, const Model& model, float dt) {
    REQUIRE(animator.advance(dt).ok());
    return describe(animator, model);
}

// How often a looping playback from unwrapped time `from` to `to` (duration 1, either
// direction) crosses a marker at `m` in [0, 1]: the instants m + k are crossed when they lie
// in (from, to] going forward or [to, from) going backward; 0 and 1 are one instant.
long loop_crossings(double m, double from, double to) {
    const double lo = std::min(from, to);
    const double hi = std::max(from, to);
    const double instant = m == 1.0 ? 0.0 : m;
    // Integers k with lo < instant + k <= hi (forward) or lo <= instant + k < hi (backward).
    const auto count = [&](bool upper_closed) {
        const double first = upper_closed ? std::floor(lo - instant) + 1 : std::ceil(lo - instant);
        const double last = upper_closed ? std::floor(hi - instant) : std::ceil(hi - instant) - 1;
        return last >= first ? long(last - first + 1) : 0L;
    };
    return count(to > from);
}

}  // namespace

TEST_CASE("events: markers in order, several per update, a loop's wrap fires its end once") {
    const auto model = marked_model();
    Animator animator(model);
    REQUIRE(animator.play(0).ok());
    // Starting on "start" does not fire it; moving onto a marker does.
    CHECK(step(animator, *model, 0.25f) == "a");
    CHECK(step(animator, *model, 0.25f) == "b");
    CHECK(step(animator, *model, 0.25f) == "");
    // The wrap: "end" and "start" are one instant, fired once each, then the loop.
    CHECK(step(animator, *model, 0.25f) == "end start looped");
    CHECK(animator.layers()[0].time == 0.0f);
    CHECK(step(animator, *model, 0.25f) == "a");
    // Several in one update, across a wrap: 0.25 -> 2.5 (two wraps).
    CHECK(step(animator, *model, 2.25f) == "b end start looped a b end start looped a b");
}

TEST_CASE("events: backwards, markers come in reverse order and the wrap fires once") {
    const auto model = marked_model();
    Animator animator(model);
    REQUIRE(animator.play(0, WrapMode::loop, -1.0f, 0.75f).ok());
    CHECK(step(animator, *model, 0.25f) == "b");
    CHECK(step(animator, *model, 0.25f) == "a");
    CHECK(step(animator, *model, 0.25f) == "start end looped");
    CHECK(animator.layers()[0].time == 1.0f);
    CHECK(step(animator, *model, 0.5f) == "b");
}

TEST_CASE("events: ping-pong fires the end markers once per turn and the others both ways") {
    const auto model = marked_model();
    Animator animator(model);
    REQUIRE(animator.play(0, WrapMode::ping_pong).ok());
    CHECK(step(animator, *model, 0.5f) == "a b");
    CHECK(step(animator, *model, 0.5f) == "end looped");
    CHECK(step(animator, *model, 0.5f) == "b");
    CHECK(step(animator, *model, 0.5f) == "a start looped");
    CHECK(step(animator, *model, 2.0f) == "a b end looped b a start looped");
}

TEST_CASE("events: a clamped clip fires up to its end, finishes once, then stays silent") {
    const auto model = marked_model();
    Animator animator(model);
    REQUIRE(animator.play(0, WrapMode::clamp).ok());
    CHECK(step(animator, *model, 3.0f) == "a b end finished");
    CHECK(step(animator, *model, 1.0f) == "");
    REQUIRE(animator.play(0, WrapMode::once, 1.0f, 0.4f).ok());
    CHECK(step(animator, *model, 1.0f) == "b end finished");
    CHECK(animator.layers().empty());
}

TEST_CASE("events: at any speed, forwards and backwards, none is missed or doubled") {
    // Random steps, some spanning several loops: every marker's count per update matches the
    // crossings of its instants on the unwrapped timeline.
    const auto model = marked_model();
    const latticeskin::Vector<Marker>& markers = model->clips[0].markers;
    for (const float speed : {1.0f, -1.0f, 3.7f, -6.1f, 0.013f}) {
        CAPTURE(speed);
        Animator animator(model, 1, 256);
        REQUIRE(animator.play(0, WrapMode::loop, speed, 0.3f).ok());
        std::mt19937 random(11);
        std::uniform_real_distribution<float> dt(0.0f, 0.7f);
        std::map<std::uint32_t, long> totals;
        double unwrapped = 0.3;
        for (int update = 0; update < 400; ++update) {
            const float t = dt(random);
            const float before = animator.layers()[0].time;
            REQUIRE(animator.advance(t).ok());
            REQUIRE_FALSE(animator.events_overflowed());
            // The unwrapped move this update, from the layer's own (wrapped) time.
            const double from = before;
            const double to = from + double(speed * t);
            std::map<std::uint32_t, long> seen;
            long loops = 0;
            for (const Event& event : animator.events()) {
                if (event.type == EventType::marker) ++seen[event.marker];
                if (event.type == EventType::looped) ++loops;
            }
            for (std::uint32_t m = 0; m < markers.size(); ++m) {
                CAPTURE(update);
                CAPTURE(markers[m].name);
                CHECK(seen[m] == loop_crossings(markers[m].time, from, to));
                totals[m] += seen[m];
            }
            CHECK(loops == loop_crossings(0.0, from, to));
            unwrapped += double(speed * t);
        }
        // Over the whole run, each marker fired once per instant passed.
        for (std::uint32_t m = 0; m < markers.size(); ++m)
            CHECK(std::abs(totals[m] - loop_crossings(markers[m].time, 0.3, unwrapped)) <= 1);
    }
}

TEST_CASE("events: turning round on a loop's wrap instant does not fire it again") {
    const auto model = marked_model();
    Animator animator(model);
    REQUIRE(animator.play(0).ok());
    CHECK(step(animator, *model, 1.0f) == "a b end start looped");
    REQUIRE(animator.set_speed(animator.layers()[0].handle, -1.0f).ok());
    // Back from the wrap (0, which is 1) to 0.5: onto "b", and neither "end" nor a loop again.
    CHECK(step(animator, *model, 0.5f) == "b");
    CHECK(animator.layers()[0].time == 0.5f);
}

TEST_CASE("events: beyond max_events the first are kept in order and overflow is reported") {
    const auto model = marked_model();
    Animator animator(model, 1, 4);
    REQUIRE(animator.play(0, WrapMode::loop, 1024.0f).ok());
    REQUIRE(animator.advance(1.0f).ok());  // 1024 loops in one update
    CHECK(describe(animator, *model) == "a b end start");
    CHECK(animator.events_overflowed());
    CHECK(animator.layers()[0].time == 0.0f);
    REQUIRE(animator.advance(1.0f / 4096.0f).ok());  // a quarter of the clip
    CHECK(describe(animator, *model) == "a");
    CHECK_FALSE(animator.events_overflowed());
    // A huge speed costs no more than the events it keeps.
    REQUIRE(animator.play(0, WrapMode::loop, 1e30f).ok());
    REQUIRE(animator.advance(1.0f).ok());
    CHECK(animator.events().size() == 4);
    CHECK(animator.layers()[0].time >= 0.0f);
    CHECK(animator.layers()[0].time < 1.0f);
}
