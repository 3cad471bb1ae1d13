#include "latticeskin/anim/local_to_model.h"

#include <cmath>

#include "affine.h"

namespace latticeskin::anim {

Status LocalToModelJob::validate() const {
    const std::size_t count = parents.size();
    if (locals.size() != count || model.size() != count || from > count) {
        return invalid_argument(
            format("local-to-model job: %zu parents, %zu locals, %zu model "
                   "matrices, from joint %u",
                   count, locals.size(), model.size(), from));
    }
    for (std::size_t joint = 0; joint < count; ++joint) {
        if (parents[joint] < -1 || parents[joint] >= std::int64_t(joint)) {
            return invalid_argument(
                format("local-to-model job: joint %zu has parent %d, which "
                       "does not come before it",
                       joint, parents[joint]));
        }
        const Transform& local = locals[joint];
        const glm::quat& q = local.rotation;
        const float norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
        bool finite = std::isfinite(norm) && std::abs(norm - 1.0f) <= 1e-3f;
        for (int c = 0; c < 3; ++c)
            finite = finite && std::isfinite(local.translation[c]) && std::isfinite(local.scale[c]);
        if (!finite) {
            return invalid_argument(
                format("local-to-model job: joint %zu has a non-finite local "
                       "or a rotation of length %g",
                       joint, double(norm)));
        }
    }
    return {};
}

bool LocalToModelJob::run() const {
    const std::size_t count = parents.size();
    if (locals.size() != count || model.size() != count || from > count) return false;
    const std::int32_t* parent_of = parents.data();
    for (std::size_t joint = from; joint < count; ++joint) {
        const std::int32_t parent = parent_of[joint];
        if (parent < 0) {
            detail::compose(locals[joint], model[joint]);
            continue;
        }
        if (parent >= std::int64_t(joint)) return false;
        glm::mat4 local;
        detail::compose(locals[joint], local);
        detail::affine_multiply(model[std::size_t(parent)], local, model[joint]);
    }
    return true;
}

}  // namespace latticeskin::anim
