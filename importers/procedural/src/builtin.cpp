#include "latticeskin/procedural/builtin.h"

#include "latticeskin/procedural/body.h"
#include "latticeskin/procedural/creature.h"

namespace latticeskin::procedural {

std::optional<BuiltinModel> parse_builtin_model(std::string_view name) {
    if (name == "default") return BuiltinModel::default_asset;
    if (name == "tube") return BuiltinModel::bending_tube;
    return std::nullopt;
}

Result<anim::Model> build_builtin_model(BuiltinModel which) {
    Result<anim::Model> model = which == BuiltinModel::bending_tube
                                    ? build_creature(bending_tube())
                                    : build_implicit_body(default_body());
    if (model) LATTICESKIN_RETURN_IF_ERROR(model->validate());
    return model;
}

}  // namespace latticeskin::procedural
