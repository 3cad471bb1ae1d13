// A character's refinement at run time: the level of detail each instance chooses (paper §5,
// managed per instance and per frame), and the memory refining instances lease.
//
// Level of detail. An instance refines its lattice primitives with a threshold it chooses every
// frame: a fraction of each primitive's rest diagonal, or pixels on screen (the caller says how
// many pixels a model unit covers at the character, e.g. with pixels_per_unit()). Below
// min_screen_diagonal pixels the character stops refining: its triangles merge back over a few
// frames (the threshold doubles each update until nothing is split) and it then costs what it
// costs without refinement. A finer threshold is approached the same way (halving per update),
// so a level of detail never changes by a whole level at once and the output stays crack-free
// throughout. Thresholds are clamped to the asset's finest (CharacterOptions::refine), for
// which the pools were sized.
//
// Memory. A refining instance needs one RefineInstance per lattice primitive. An instance owns
// them when made without a pool; with a RefinementPool it leases them while it refines and
// gives them back once it has merged back to its input, so a crowd holds refinement memory only
// for the characters near enough to refine. A pool is shared by instances on any threads
// (leasing takes a lock, at most once per change of level of detail, never per frame).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/refine/refine_instance.h"

namespace latticeskin::character {

class CharacterAsset;

struct RefinementLod {
    enum class Mode : std::uint8_t {
        off,       // no refinement
        fraction,  // threshold: a fraction of each primitive's rest diagonal
        pixels,    // threshold: pixels on screen, through set_pixels_per_unit()
    };
    Mode mode = Mode::fraction;
    double threshold = 3e-3;
    // Pixels mode: below this many pixels of the character's rest diagonal on screen, no
    // refinement.
    double min_screen_diagonal = 64.0;
    double hysteresis = 0.5;      // as refine::RefineSettings::hysteresis
    std::uint32_t max_depth = 4;  // at most the asset's
    // Exact criterion evaluations per update for the whole instance (shared by its primitives
    // by triangle count); 0: unbounded.
    std::uint32_t evaluation_budget = 0;
};

// Positive, finite numbers in range.
Status validate(const RefinementLod& lod);

// Pixels covered by one model unit at `point` (model space), for a camera `clip_from_model`
// (projection * view * model) and a viewport of `viewport` pixels: the larger singular value of
// the model-to-pixels Jacobian at the point, so no direction is under-refined. 0 behind the
// camera.
float pixels_per_unit(const glm::mat4& clip_from_model, const glm::vec2& viewport,
                      const glm::vec3& point);

// One refining instance's state: a RefineInstance per lattice primitive of an asset.
struct RefinementSlot {
    Vector<refine::RefineInstance> refiners;
    std::size_t bytes() const;
};

// Makes a slot for `asset` (pools sized by its options and recorded peaks).
Result<RefinementSlot> make_refinement_slot(const CharacterAsset& asset);

// Slots for instances of one asset, leased while they refine. Shared by threads; not movable
// (instances point to it).
class RefinementPool {
public:
    static Result<UniquePtr<RefinementPool>> create(std::shared_ptr<const CharacterAsset> asset,
                                                    std::uint32_t slots);

    RefinementPool(const RefinementPool&) = delete;
    RefinementPool& operator=(const RefinementPool&) = delete;

    const CharacterAsset& asset() const { return *asset_; }
    std::uint32_t slot_count() const { return static_cast<std::uint32_t>(slots_.size()); }
    std::uint32_t leased() const;
    std::size_t bytes() const;

    // A free slot, reset to the input, or null when all are leased.
    RefinementSlot* lease();
    // Gives a slot back (reset, so the next lease starts from the input).
    void release(RefinementSlot* slot);

private:
    RefinementPool() = default;
    std::shared_ptr<const CharacterAsset> asset_;
    Vector<RefinementSlot> slots_;
    mutable std::mutex mutex_;
    Vector<std::uint32_t> free_;
};

}  // namespace latticeskin::character
