#include "latticeskin/control/controller.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace latticeskin::control {

Status check_frame(const char* who, const lattice::LatticeDims& dims, const ControlFrame& frame,
                   std::span<const glm::vec3> control_points) {
    if (!(std::isfinite(frame.dt) && frame.dt >= 0.0))
        return invalid_argument(format("%s: time step %g must be finite and >= 0", who, frame.dt));
    if (control_points.size() != dims.point_count()) {
        return invalid_argument(format("%s: %zu control points given, the %ux%ux%u lattice has %zu",
                                       who, control_points.size(), dims.nx, dims.ny, dims.nz,
                                       dims.point_count()));
    }
    return {};
}

ControllerStack::ControllerStack(const lattice::Lattice& lattice)
    : dims_(lattice.dims()), rest_points_(lattice.rest_points_float()) {}

Status ControllerStack::push(UniquePtr<Controller> controller) {
    if (controller == nullptr) return invalid_argument("controller stack: null controller");
    const lattice::LatticeDims& d = controller->dims();
    if (!(d == dims_)) {
        return invalid_argument(format(
            "controller stack: controller %zu is for a %ux%ux%u lattice, the stack's is %ux%ux%u",
            controllers_.size(), d.nx, d.ny, d.nz, dims_.nx, dims_.ny, dims_.nz));
    }
    controllers_.push_back(std::move(controller));
    return {};
}

Status ControllerStack::update(const ControlFrame& frame, std::span<glm::vec3> control_points) {
    LATTICESKIN_RETURN_IF_ERROR(check_frame("controller stack", dims_, frame, control_points));
    std::copy(rest_points_.begin(), rest_points_.end(), control_points.begin());
    for (std::size_t i = 0; i < controllers_.size(); ++i) {
        Status status = controllers_[i]->update(frame, control_points);
        if (!status.ok()) return status.with_context(format("controller stack[%zu]: ", i));
    }
    return {};
}

void ControllerStack::reset() {
    for (const UniquePtr<Controller>& controller : controllers_)
        controller->reset();
}

}  // namespace latticeskin::control
