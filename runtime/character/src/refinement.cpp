#include "latticeskin/character/refinement.h"

#include <algorithm>
#include <cmath>

#include "latticeskin/character/character.h"

namespace latticeskin::character {

Status validate(const RefinementLod& lod) {
    const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
    if (!positive(lod.threshold)) {
        return invalid_argument(
            format("refinement lod: threshold %g must be positive and finite", lod.threshold));
    }
    if (!(lod.min_screen_diagonal >= 0.0) || !std::isfinite(lod.min_screen_diagonal)) {
        return invalid_argument(
            format("refinement lod: min_screen_diagonal %g must be finite and "
                   "not negative",
                   lod.min_screen_diagonal));
    }
    if (!(lod.hysteresis > 0.0 && lod.hysteresis <= 1.0)) {
        return invalid_argument(
            format("refinement lod: hysteresis %g must lie in (0, 1]", lod.hysteresis));
    }
    if (lod.max_depth > refine::max_refine_depth) {
        return invalid_argument(format("refinement lod: max_depth %u exceeds %u", lod.max_depth,
                                       refine::max_refine_depth));
    }
    if (lod.mode > RefinementLod::Mode::pixels) {
        return invalid_argument("refinement lod: unknown mode");
    }
    return {};
}

float pixels_per_unit(const glm::mat4& clip_from_model, const glm::vec2& viewport,
                      const glm::vec3& point) {
    const glm::vec4 clip = clip_from_model * glm::vec4(point, 1.0f);
    if (!(clip.w > 0.0f)) return 0.0f;
    // Pixel coordinates: (clip.xy / clip.w * 0.5 + 0.5) * viewport. Their derivative along model
    // axis a: (column_a.xy - ndc.xy * column_a.w) / w, scaled by viewport / 2.
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    glm::vec2 rows[3];
    for (int a = 0; a < 3; ++a) {
        const glm::vec4& column = clip_from_model[a];
        rows[a] = (glm::vec2(column) - ndc * column.w) / clip.w * (0.5f * viewport);
    }
    // J J^T (2x2) from the columns of J (the rows above): its larger eigenvalue.
    float xx = 0.0f, xy = 0.0f, yy = 0.0f;
    for (const glm::vec2& r : rows) {
        xx += r.x * r.x;
        xy += r.x * r.y;
        yy += r.y * r.y;
    }
    const float mean = 0.5f * (xx + yy);
    const float spread = std::sqrt(std::max(0.0f, 0.25f * (xx - yy) * (xx - yy) + xy * xy));
    return std::sqrt(mean + spread);
}

std::size_t RefinementSlot::bytes() const {
    std::size_t bytes = refiners.capacity() * sizeof(refine::RefineInstance);
    for (const refine::RefineInstance& r : refiners)
        bytes += r.capacity().bytes;
    return bytes;
}

Result<RefinementSlot> make_refinement_slot(const CharacterAsset& asset) {
    RefinementSlot slot;
    slot.refiners.reserve(asset.primitives().size());
    for (const LatticePrimitive& lp : asset.primitives()) {
        Result<refine::RefineInstance> refiner =
            refine::RefineInstance::create(lp.refine_mesh, lp.refine_options);
        if (!refiner) return refiner.status();
        slot.refiners.push_back(std::move(refiner).value());
    }
    return slot;
}

Result<UniquePtr<RefinementPool>> RefinementPool::create(
    std::shared_ptr<const CharacterAsset> asset, std::uint32_t slots) {
    if (!asset->options().refinement) {
        return invalid_argument("refinement pool: the asset was built without refinement");
    }
    UniquePtr<RefinementPool> pool(
        ::new (detail::allocate(sizeof(RefinementPool), alignof(RefinementPool))) RefinementPool());
    pool->slots_.reserve(slots);
    for (std::uint32_t s = 0; s < slots; ++s) {
        Result<RefinementSlot> slot = make_refinement_slot(*asset);
        if (!slot) return slot.status();
        pool->slots_.push_back(std::move(slot).value());
    }
    for (std::uint32_t s = slots; s-- > 0;)
        pool->free_.push_back(s);
    pool->asset_ = std::move(asset);
    return pool;
}

std::uint32_t RefinementPool::leased() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return slot_count() - static_cast<std::uint32_t>(free_.size());
}

std::size_t RefinementPool::bytes() const {
    std::size_t bytes = sizeof(RefinementPool) + free_.capacity() * sizeof(std::uint32_t);
    for (const RefinementSlot& slot : slots_)
        bytes += sizeof(RefinementSlot) + slot.bytes();
    return bytes;
}

RefinementSlot* RefinementPool::lease() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return nullptr;
    RefinementSlot* slot = &slots_[free_.back()];
    free_.pop_back();  // within capacity: no allocation
    return slot;
}

void RefinementPool::release(RefinementSlot* slot) {
    // Reset outside the lock: it touches only the slot, which nobody else holds.
    for (refine::RefineInstance& r : slot->refiners)
        r.reset();
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(static_cast<std::uint32_t>(slot - slots_.data()));
}

double CharacterAsset::diagonal() const {
    double diagonal = 0.0;
    for (const SkeletonLattice& skeleton_lattice : skeleton_lattices_)
        diagonal = std::max(diagonal, skeleton_lattice.diagonal);
    return diagonal;
}

}  // namespace latticeskin::character
