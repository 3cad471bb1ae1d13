// The runtime's memory comes from latticeskin_allocate (latticeskin/common/memory.h): this
// program replaces it, as a game would, with one that counts, and checks that loading a bake,
// making instances (with their own refinement and from a pool), playing them and destroying
// them allocate only through it — the test support's operator new counts every other
// allocation — and that every block goes back with the size and alignment it came with.
#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <latticeskin/character/bake.h>
#include <latticeskin/character/character.h>
#include <latticeskin/character/refinement.h>
#include <latticeskin/common/memory.h>
#include <latticeskin/offline/bake_writer.h>
#include <latticeskin/offline/character_builder.h>
#include <latticeskin/procedural/creature.h>
#include "allocation_counter.h"
#include "require_ok.h"

namespace {

// Each block starts with a header recording what it was asked for; deallocate checks it.
struct Header {
    std::size_t size;
    std::size_t alignment;
};

std::atomic<long> allocations{0};
std::atomic<long> live_blocks{0};
std::atomic<long> mismatched{0};

std::size_t header_space(std::size_t alignment) {
    return alignment < sizeof(Header) ? sizeof(Header) : alignment;
}

}  // namespace

extern "C" void* latticeskin_allocate(std::size_t size, std::size_t alignment) {
    if (alignment < alignof(Header)) alignment = alignof(Header);
    const std::size_t front = header_space(alignment);
    const std::size_t total = (front + size + alignment - 1) / alignment * alignment;
    auto* block = static_cast<unsigned char*>(std::aligned_alloc(alignment, total));
    if (block == nullptr) return nullptr;
    allocations.fetch_add(1, std::memory_order_relaxed);
    live_blocks.fetch_add(1, std::memory_order_relaxed);
    unsigned char* memory = block + front;
    const Header header{size, alignment};
    std::memcpy(memory - sizeof(Header), &header, sizeof(Header));
    return memory;
}

extern "C" void latticeskin_deallocate(void* pointer, std::size_t size, std::size_t alignment) {
    if (pointer == nullptr) return;
    if (alignment < alignof(Header)) alignment = alignof(Header);
    auto* memory = static_cast<unsigned char*>(pointer);
    Header header;
    std::memcpy(&header, memory - sizeof(Header), sizeof(Header));
    if (header.size != size || header.alignment != alignment) mismatched.fetch_add(1);
    live_blocks.fetch_sub(1, std::memory_order_relaxed);
    std::free(memory - header_space(header.alignment));
}

namespace {

using namespace latticeskin;

// A walker with names too long for any string's inline buffer, baked.
Vector<std::uint8_t> walker_bake() {
    anim::Model model = test::require_ok(procedural::build_creature(procedural::walker()));
    model.skeleton.names[0] = "a joint name longer than any small-string buffer";
    model.clips[0].name = "a clip name longer than any small-string buffer";
    return offline::save_bake(test::require_ok(
        offline::build_character(new_shared<const anim::Model>(std::move(model)))));
}

struct Counts {
    long operator_new = test::allocation_count();
    long hook = allocations.load();
};

}  // namespace

TEST_CASE("the runtime allocates only through latticeskin_allocate, and frees all it took") {
    const Vector<std::uint8_t> bake = walker_bake();
    const long live_before = live_blocks.load();
    // No test macro inside the counted window: doctest allocates for its own bookkeeping.
    const Counts before;
    bool loaded = false, created = false, updated = true;
    bool long_name_kept = false;
    std::uint32_t most_splits[2] = {0, 0};
    {
        Result<character::CharacterAsset> bake_asset = character::load_bake(bake, "walker.bake");
        loaded = bake_asset.ok();
        if (loaded) {
            const std::shared_ptr<const character::CharacterAsset> asset =
                new_shared<const character::CharacterAsset>(std::move(bake_asset).value());
            long_name_kept = asset->model().skeleton.names[0] ==
                             "a joint name longer than any small-string buffer";
            Result<character::CharacterInstance> own = character::CharacterInstance::create(asset);
            Result<UniquePtr<character::RefinementPool>> pool =
                character::RefinementPool::create(asset, 2);
            character::InstanceOptions pooled_options;
            pooled_options.refinement_pool = pool.ok() ? pool->get() : nullptr;
            Result<character::CharacterInstance> pooled =
                character::CharacterInstance::create(asset, pooled_options);
            created = own.ok() && pool.ok() && pooled.ok();
            if (created) {
                character::RefinementLod lod;
                lod.mode = character::RefinementLod::Mode::fraction;
                updated = pooled->set_refinement_lod(lod).ok();
                character::CharacterInstance* instances[2] = {&*own, &*pooled};
                for (int i = 0; i < 2; ++i) {
                    updated = updated && instances[i]->animation().animator().play(0).ok();
                    for (int frame = 0; frame < 30 && updated; ++frame) {
                        updated = instances[i]->update(1.0f / 30.0f).ok() &&
                                  instances[i]->refinement(0) != nullptr;
                        if (updated) {
                            most_splits[i] = std::max(
                                most_splits[i], instances[i]->refinement(0)->stats().live_splits);
                        }
                    }
                }
            }
        }
    }
    const Counts after;
    REQUIRE(loaded);
    REQUIRE(created);
    CHECK(updated);
    CHECK(long_name_kept);                             // the names came through the hook too
    CHECK(most_splits[0] > 0);                         // the refinement's pools were in use, own
    CHECK(most_splits[1] > 0);                         // and leased
    CHECK(after.operator_new == before.operator_new);  // nothing went around the hook
    CHECK(after.hook > before.hook);
    CHECK(live_blocks.load() == live_before);  // everything taken was given back
    CHECK(mismatched.load() == 0);             // with the size and alignment it came with
}
