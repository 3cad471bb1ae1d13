// How latticeskin-inspect deforms a mesh instance for --mode: one Deformer per mode, so that
// another mode (the skeletal lattice) is one more class and one more line in make_deformer.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include <glm/vec3.hpp>

#include "lattice_arguments.h"
#include "latticeskin/anim/instance.h"
#include "latticeskin/common/status.h"

namespace latticeskin::inspect {

class Deformer {
public:
    virtual ~Deformer() = default;
    // Model-space positions of one primitive of one mesh instance, for the instance's
    // current pose (ModelInstance::evaluate has run).
    virtual Status deform(anim::ModelInstance& instance, std::uint32_t mesh_instance,
                          std::uint32_t primitive, std::span<glm::vec3> positions) = 0;
};

// The modes --mode accepts, for the usage line.
const char* deformer_modes();
// Whether make_deformer knows `mode`.
bool is_deformer_mode(std::string_view mode);

// The deformer for `mode` ("lbs" or "lattice"), prepared for `model`: "lattice" uses `baked`
// when given (a bake's asset, whose model is `model`), else builds the asset `lattice` asks for.
Result<std::unique_ptr<Deformer>> make_deformer(
    std::string_view mode, std::shared_ptr<const anim::Model> model,
    const tools::LatticeArguments& lattice,
    std::shared_ptr<const character::CharacterAsset> baked = nullptr);

}  // namespace latticeskin::inspect
