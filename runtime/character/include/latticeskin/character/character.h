// A skinned glTF character on the layered deformation system (paper §6.2–6.3): its skins move
// the control points of an EFFD lattice (one per skeleton: SkeletonLattice) through per-bone
// coefficients, and the lattice deforms the mesh. CharacterAsset is everything computed offline —
// built from a Model (latticeskin/offline/character_builder.h), or loaded from a bake file (bake.h)
// — and is immutable and shared; CharacterInstance is one animated character.
//
// Per vertex the set-up decides, from the error the fitted lattice leaves against the glTF's
// own linear blend skinning over sampled poses of every clip, how the vertex moves:
//   error <= threshold / 2          follows the lattice (direct_weight 0);
//   threshold / 2 .. threshold      a blend of lattice and direct skinning (0 < weight < 1);
//   error >  threshold              its bones directly (weight 1), like plain LBS.
// Vertices a morph target displaces, or outside a loaded lattice, follow their bones directly
// too (morph deltas are rest-space offsets that the lattice, fitted to the unmorphed mesh, does
// not carry). The fraction of vertices on the lattice is reported (lattice_vertex_fraction).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "latticeskin/anim/instance.h"
#include "latticeskin/anim/model.h"
#include "latticeskin/character/refinement.h"
#include "latticeskin/common/log.h"
#include "latticeskin/common/memory.h"
#include "latticeskin/common/status.h"
#include "latticeskin/control/skeletal.h"
#include "latticeskin/lattice/deform.h"
#include "latticeskin/lattice/lattice.h"
#include "latticeskin/refine/refine_instance.h"
#include "latticeskin/refine/refine_mesh.h"

namespace latticeskin::character {

// How the lattice around a skeleton's bind-pose vertices is chosen (offline::fit_box_lattice).
struct LatticeFitOptions {
    // Control points per axis; when absent they follow from cell_size.
    std::optional<lattice::LatticeDims> resolution;
    // Target cell edge as a fraction of the bind-pose bounding-box diagonal.
    double cell_size = 0.045;
    // The cell size grows until the lattice has at most this many control points (4096 fill
    // one std140 uniform block of vec4, the GPU path the design names).
    std::uint32_t max_control_points = 4096;
    // Space between the vertices and the deformable region's faces, fraction of the diagonal.
    double margin = 0.02;
};

// A character's refinement looks at a quarter of its lattice per update: every cell moves every
// frame, and a decision four frames late costs nothing visible (docs/refinement.md).
inline refine::RefineOptions character_refine_defaults() {
    refine::RefineOptions options;
    options.threshold = 3e-3;
    options.sweep_period = 4;
    return options;
}

struct CharacterOptions {
    LatticeFitOptions lattice;
    control::SkeletalFitOptions skeletal;
    // Fitted error (fraction of the bind-pose diagonal) above which a vertex follows its bones
    // directly; half of it starts the blend.
    double direct_threshold = 0.02;
    // Poses sampled per clip, evenly over its duration, to measure the fitted error (the rest
    // pose is always sampled too).
    std::uint32_t samples_per_clip = 48;

    // Adaptive refinement of the lattice-driven triangles (paper §5), per instance. Triangles
    // touching a vertex with a direct weight above zero are never refined: they are drawn with
    // the skinning program, whose vertices do not follow Eq. 1 alone; their lattice neighbours'
    // edge midpoints still cut them, so the output stays crack-free.
    // The threshold is coarser than RefineOptions' default: a character's meshes are already
    // tessellated for their bends, and every frame moves every cell, so finer thresholds cost
    // per-frame work on most of the mesh (see the skin suite of latticeskin-bench).
    bool refinement = true;
    refine::RefineOptions refine = character_refine_defaults();
    // The set-up records what each primitive's refinement needs over the sampled poses at these
    // finest settings (RefinementPeaks, with a triangle budget of refine_budget_factor times
    // its triangles), and instances are sized by those peaks with a margin (refinement_budgets),
    // never beyond that budget. refine.triangle_budget set: that budget (and refine's other
    // budgets, 0 = the worst case) instead.
    double refine_budget_factor = 4.0;
};

// The most a primitive's refinement needed over the set-up's sampled poses (every clip, the
// rest pose too), each pose updated until its decisions settle, at CharacterOptions::refine's
// settings: output triangles, live splits, touched roots and added vertices. All zero when not
// recorded (refinement off).
struct RefinementPeaks {
    std::uint32_t triangles = 0;
    std::uint32_t splits = 0;
    std::uint32_t touched_roots = 0;
    std::uint32_t vertices = 0;
    bool operator==(const RefinementPeaks&) const = default;
};

// The refine options instances of a primitive with `triangles` triangles are made with: the
// options' refine settings, and budgets of 1.25 times the peaks' growth over the input plus a
// little slack (the animation plays poses between the sampled ones, and level-of-detail changes
// merge a few updates late), capped at refine_triangle_budget; refine.triangle_budget set, or
// no peaks recorded: refine's budgets as given (and refine_triangle_budget).
refine::RefineOptions refinement_budgets(const CharacterOptions& options, std::uint32_t triangles,
                                         const RefinementPeaks& peaks);

// cell_size positive and margin >= 0, both finite (fit_box_lattice checks the rest).
Status validate(const LatticeFitOptions& options);

// Every number in range (finite, positive where it must be; at most 4096 samples per clip),
// refine options included. The set-up (offline::build_character) and load_bake check it.
Status validate(const CharacterOptions& options);

// The triangle budget of a primitive's refinement with `triangles` triangles: refine's own
// budget, or refine_budget_factor times the triangles, within [triangles, max_refine_budget].
std::uint32_t refine_triangle_budget(const CharacterOptions& options, std::uint32_t triangles);

// A joint of a skeleton lattice, and where its skinning matrix comes from: the first of the
// lattice's skins that has it (every skin of the lattice that has it binds it with the same
// inverse bind matrix, so that skin's matrix serves them all).
struct LatticeJoint {
    std::uint32_t joint = 0;  // into anim::Skeleton
    std::uint32_t skin = 0;   // into Model::skins
    std::uint32_t index = 0;  // into that skin's joints
};

// One lattice and one set of control points for the skins of one skeleton: skins whose joint
// sets intersect (transitively) share it when every joint they share has the same inverse bind
// matrix in each of them (their vertices then lie in one bind space). Its coefficients, and
// its primitives' direct parts and JointBounds, index `joints`: one skinning matrix per joint
// serves every skin of the lattice.
struct SkeletonLattice {
    Vector<std::uint32_t> skins;  // into Model::skins, ascending
    // The skins' joints: each skin's in its order, those an earlier skin has listed once.
    Vector<LatticeJoint> joints;
    // Per skin of `skins`, per joint of that skin: its index into `joints`.
    Vector<Vector<std::uint32_t>> joint_maps;
    lattice::Lattice lattice;
    control::SkeletalLatticeWeights weights;  // over `joints`
    double diagonal = 0.0;                    // of the bound vertices' bind-pose bounds

    // The joint map of Model::skins[skin], or empty when the lattice does not serve it.
    std::span<const std::uint32_t> joint_map(std::uint32_t skin) const;
    // The skinning matrix of each of `joints` from the skins' matrices of `animation` (its
    // model's skins), into `out` (joints.size() entries, asserted). No allocation.
    void gather_skinning_matrices(const anim::ModelInstance& animation,
                                  std::span<glm::mat4> out) const;
};

// Bounds of some vertices of a primitive under any morph weights w: their rest box plus, per
// morph target, the box of that target's displacements of them, so they lie in
// rest + sum_t w_t * displacements[t] (interval arithmetic).
struct MorphableBounds {
    lattice::Aabb rest;
    Vector<lattice::Aabb> displacements;  // per morph target (empty: it moves no position)

    lattice::Aabb morphed(std::span<const float> weights) const;
};

// A group of a drawn primitive's vertices on the reference path (not skinned): its mesh
// instance (for the morph weights), its joint and its local bounds.
struct ReferenceBounds {
    std::uint32_t mesh_instance = 0;
    std::uint32_t joint = 0;
    MorphableBounds local;
};

// A joint of a lattice primitive's skeleton lattice (into SkeletonLattice::joints) and the
// bind-space bounds of a group of the directly
// skinned (or blended) vertices it influences. A linearly blended vertex lies in the hull of
// its joints' images, so the union of these boxes, each moved by its joint, bounds every such
// vertex.
struct JointBounds {
    std::uint32_t joint = 0;
    MorphableBounds local;
};

// Where the lattice carries a primitive's points within one cell: the part of the cell's
// parameter cube they occupy, as per-axis matrices that turn the cell's 4 B-spline control
// points along that axis into the 4 Bezier control points of the polynomial over that part
// (columns: control points, rows: Bezier points). The 64 points these make from the cell's
// current control points contain every deformed point of the part (Bernstein convex hull).
struct CellPatch {
    std::uint32_t cell = 0;
    glm::mat4 bezier[3]{};
};

// A drawn primitive of a skinned mesh bound to its skin's skeleton lattice. Shared by every mesh
// instance that draws this mesh with this skin.
struct LatticePrimitive {
    std::uint32_t mesh = 0;
    std::uint32_t primitive = 0;
    std::uint32_t skin = 0;                 // into Model::skins
    std::uint32_t skeleton_lattice = 0;     // into CharacterAsset::skeleton_lattices()
    Vector<lattice::Embedding> embeddings;  // per vertex; outside for vertices off the lattice
    Vector<float> direct_weight;            // per vertex: 0 lattice .. 1 direct skinning
    // Per vertex: the primitive's normals, or area-weighted face normals when it has none.
    Vector<glm::vec3> normals;
    // The vertices with direct_weight > 0 and their rest data, influences (joints indexing the
    // skeleton lattice's joints) and morph targets, compacted, so the CPU path skins only those.
    Vector<std::uint32_t> direct_vertices;
    anim::Primitive direct_part;
    lattice::CellGroupedEmbeddings grouped;  // the lattice vertices, for the CPU path
    std::uint32_t lattice_vertex_count = 0;  // direct_weight == 0
    // The refinement forest's shared data; its corners() are the primitive's vertices, in
    // order, with their normals carried into the lattice (RefineVertex::lattice_normal).
    refine::RefineMesh refine_mesh;
    // What the set-up measured its refinement to need (memory by demand).
    RefinementPeaks refine_peaks;
    // What each instance's refinement of it is made with (refinement_budgets: budgets from the
    // peaks, boundary policy, the finest settings instances may ask for); refine::plan_capacity
    // tells a renderer the sizes.
    refine::RefineOptions refine_options;
    // The cells its vertices with a direct weight below 1, and (with refinement) every point
    // its refinable triangles can gain, lie in, with the parts they occupy (bounds()).
    Vector<CellPatch> patches;
    // Per group of its direct_vertices, per joint influencing one of them (bounds()).
    Vector<JointBounds> direct_bounds;
};

class CharacterAsset {
public:
    // Move-only: refinement meshes and instances point into it.
    CharacterAsset(CharacterAsset&&) = default;
    CharacterAsset& operator=(CharacterAsset&&) = default;
    CharacterAsset(const CharacterAsset&) = delete;
    CharacterAsset& operator=(const CharacterAsset&) = delete;

    const anim::Model& model() const { return *model_; }
    const std::shared_ptr<const anim::Model>& shared_model() const { return model_; }
    const CharacterOptions& options() const { return options_; }
    // Built with a given lattice (offline::build_character_with_lattice) rather than a fitted box.
    bool lattice_given() const { return lattice_given_; }
    std::span<const SkeletonLattice> skeleton_lattices() const { return skeleton_lattices_; }
    std::span<const LatticePrimitive> primitives() const { return primitives_; }
    std::span<const ReferenceBounds> reference_bounds() const { return reference_bounds_; }
    // The LatticePrimitive index of (mesh instance, primitive), or -1: the reference path
    // (unskinned, not drawn, or a skin without lattice).
    std::int32_t lattice_primitive(std::uint32_t mesh_instance, std::uint32_t primitive) const;

    // Vertices following the lattice / all vertices of lattice-bound primitives.
    double lattice_vertex_fraction() const;
    // The largest bind-pose diagonal of its skeleton lattices' vertices: the character's size.
    double diagonal() const;

private:
    friend struct CharacterAssetAccess;
    CharacterAsset() = default;

    std::shared_ptr<const anim::Model> model_;
    CharacterOptions options_;
    bool lattice_given_ = false;
    Vector<SkeletonLattice> skeleton_lattices_;
    Vector<LatticePrimitive> primitives_;
    Vector<ReferenceBounds> reference_bounds_;
    // Per mesh instance, the LatticePrimitive of its first primitive (primitives follow in
    // order), or -1.
    Vector<std::int32_t> first_primitive_;
};

// How an instance is made.
struct InstanceOptions {
    // false: the instance never refines and holds no refinement memory (its level of detail
    // stays off).
    bool refinement = true;
    // Where its refinement's memory comes from while it refines: leased from this pool (which
    // must outlive the instance), or, when null, its own, made here.
    RefinementPool* refinement_pool = nullptr;
    // Layers its animator plays at most (anim/animator.h); a call that would need more fails
    // with an error naming the limit and changes nothing, so no layer is ever dropped silently.
    std::uint32_t max_layers = 4;
};

// One animated character. Everything a frame needs is allocated here (or leased from a
// refinement pool), so update() never allocates; instances of one asset update on different
// threads independently.
//
// Animation goes through animation() (anim::ModelInstance). Layer handles, events and root
// motion are the animator's; a pose hook set on animation() (IK, anim/ik.h) runs between
// blending and the joint matrices, so the lattice, its controllers and the refinement all see
// the final pose.
class CharacterInstance {
public:
    // An instance of `asset`, at the rest pose with its controller stacks and refinement set
    // up. Fails, changing nothing, when the asset is null, options.max_layers is 0, the pool
    // was made for another asset, or the rest pose's update fails.
    static Result<CharacterInstance> create(std::shared_ptr<const CharacterAsset> asset,
                                            const InstanceOptions& options = {});
    CharacterInstance(CharacterInstance&&) noexcept = default;
    CharacterInstance& operator=(CharacterInstance&&) noexcept = default;
    CharacterInstance(const CharacterInstance&) = delete;
    CharacterInstance& operator=(const CharacterInstance&) = delete;

    const CharacterAsset& asset() const { return *asset_; }
    const std::shared_ptr<const CharacterAsset>& shared_asset() const { return asset_; }
    anim::ModelInstance& animation() { return animation_; }
    const anim::ModelInstance& animation() const { return animation_; }

    // One frame: advance playback by dt, then the pose at the animator's new times (pose hook
    // included), joint matrices, every skeleton lattice's controller stack (dt seconds of it), then
    // the refinement of every lattice primitive at the instance's level of detail. A dt that is
    // not finite and >= 0 is refused before anything changes.
    Status update(float dt);
    // The same without advancing time (controllers see dt = 0: a mass-spring takes no step).
    Status evaluate();
    // Runs the controller stacks on the current joint matrices (after editing the pose and
    // calling animation().update_matrices()), then the refinement; dt as for update().
    Status update_from_matrices(float dt = 0.0f);

    // The refinement's level of detail from the next update on (refinement.h). Refused (and
    // nothing changes) when invalid.
    Status set_refinement_lod(const RefinementLod& lod);
    const RefinementLod& refinement_lod() const { return lod_; }
    // Pixels mode: pixels per model unit at the character this frame (pixels_per_unit()).
    // Refused when negative or not finite.
    Status set_pixels_per_unit(float pixels);
    // Whether the instance refines now (its lattice primitives' refinement() are non-null).
    bool refining() const { return active_; }
    // Updates in which the instance wanted to refine but its pool had no free slot.
    std::uint64_t refinement_starved() const { return starved_; }
    // Time the last update spent in its refinement stage (the level of detail's thresholds and
    // every lattice primitive's RefineInstance::update), on std::chrono::steady_clock: what a
    // renderer reports as the refinement's share of its frame. Zero when that update did not
    // refine. Two clock reads per refining update; allocates nothing.
    std::chrono::nanoseconds refinement_time() const { return refinement_time_; }

    // A skeleton lattice's controller stack: a SkeletalController at the bottom; push controllers
    // on top (mass-spring jiggle, DMFFD, ...) to layer them over the skeleton. Null when
    // skeleton_lattice is out of range.
    control::ControllerStack* controllers(std::uint32_t skeleton_lattice) {
        return skeleton_lattice < stacks_.size() ? &stacks_[skeleton_lattice] : nullptr;
    }

    // A skeleton lattice's current control points, in model space; empty when skeleton_lattice is
    // out of range.
    std::span<const glm::vec3> control_points(std::uint32_t skeleton_lattice) const;
    std::span<glm::vec3> control_points(std::uint32_t skeleton_lattice);
    // The skinning matrix of each of a skeleton lattice's joints (SkeletonLattice::joints) at the
    // last update: what its controller stack and its primitives' direct parts are skinned with;
    // empty when skeleton_lattice is out of range.
    std::span<const glm::mat4> skinning_matrices(std::uint32_t skeleton_lattice) const;
    // Model-space bounds of everything this instance draws this frame, refined vertices
    // included: per lattice primitive the boxes of its patches' Bezier points (see CellPatch)
    // and of its JointBounds moved by their joints, and the reference-path primitives' bounds
    // moved by their joints, morph weights applied, widened by 1e-5 of the largest coordinate
    // for rounding. Allocates nothing.
    lattice::AabbF bounds() const;

    // The CPU deformation of one primitive of one mesh instance (its own vertices, no
    // refinement), in model space: lattice vertices by Eq. 1 (normals from the FFD Jacobian),
    // direct ones by their bones, blended ones in between; reference-path primitives as
    // anim::ModelInstance::deform. `normals` may be empty.
    Status deform(std::uint32_t mesh_instance, std::uint32_t primitive,
                  std::span<glm::vec3> positions, std::span<glm::vec3> normals = {});

    // The refinement of a lattice primitive this frame (null while the instance does not
    // refine: draw the primitive's own triangles): output vertices and triangles with dirty
    // ranges, for a renderer to upload; its first vertices are the primitive's own, in order.
    // When an instance starts refining, every triangle of the output is dirty.
    const refine::RefineInstance* refinement(std::uint32_t lattice_primitive) const;
    // The CPU deformation of that refined output: vertices() of refinement(), deformed as
    // deform() deforms the primitive's own. `mesh_instance` supplies the morph weights.
    Status deform_refined(std::uint32_t mesh_instance, std::uint32_t lattice_primitive,
                          std::span<glm::vec3> positions, std::span<glm::vec3> normals = {});

private:
    // Allocates everything; create() then sets up what can fail.
    CharacterInstance(std::shared_ptr<const CharacterAsset> asset, const InstanceOptions& options);
    std::shared_ptr<const CharacterAsset> asset_;
    anim::ModelInstance animation_;
    // Applies the direct half of a lattice primitive to its first vertices.
    void blend_direct_part(const LatticePrimitive& lp, std::uint32_t mesh_instance,
                           std::span<glm::vec3> positions, std::span<glm::vec3> normals);

    Vector<glm::vec3> control_points_;                 // all skeleton lattices, concatenated
    Vector<std::uint32_t> first_control_point_;        // per skeleton lattice
    Vector<glm::mat4, cache_line> skinning_matrices_;  // all skeleton lattices' joints
    Vector<std::uint32_t> first_joint_;                // per skeleton lattice
    Vector<glm::vec3> direct_positions_;               // scratch, largest direct part
    Vector<glm::vec3> direct_normals_;
    Vector<glm::vec3> morphed_positions_;
    Vector<glm::vec3> morphed_normals_;
    Vector<control::ControllerStack> stacks_;  // per skeleton lattice
    // Refinement: the level of detail, the slot while refining (its own, or leased from
    // pool_), each lattice primitive's current threshold (a fraction of its diagonal, moving
    // toward the target by at most a factor 2 per update) and evaluation budget share.
    bool update_refinement();
    void stop_refining();
    static constexpr double max_threshold = 1e3;  // fraction of the diagonal: nothing exceeds it
    bool refinable_ = false;  // the asset and the instance options allow refinement
    RefinementLod lod_;
    float pixels_per_unit_ = 0.0f;
    RefinementPool* pool_ = nullptr;
    // Gives a leased slot back to its pool, or deletes the instance's own.
    struct SlotReturn {
        RefinementPool* pool;  // null: the own slot (value-initialised by unique_ptr)
        void operator()(RefinementSlot* slot) const;
    };
    std::unique_ptr<RefinementSlot, SlotReturn> slot_;  // own, or leased while active_
    bool active_ = false;                               // refining (refinement() non-null)
    bool wanted_ = false;                               // the level of detail asks for refinement
    Vector<double> thresholds_;
    Vector<std::uint32_t> budget_shares_;
    std::uint64_t starved_ = 0;
    std::chrono::nanoseconds refinement_time_{0};
};

}  // namespace latticeskin::character
