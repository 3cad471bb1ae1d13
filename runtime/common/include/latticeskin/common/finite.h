// Finiteness checks for the values the runtime validates (a NaN or an infinity in an input is
// refused by name, never carried into a frame).
#pragma once

#include <cmath>
#include <concepts>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

namespace latticeskin {

template <std::floating_point T>
bool is_finite(T x) {
    return std::isfinite(x);
}

template <glm::length_t N, std::floating_point T, glm::qualifier Q>
bool is_finite(const glm::vec<N, T, Q>& v) {
    for (glm::length_t i = 0; i < N; ++i)
        if (!std::isfinite(v[i])) return false;
    return true;
}

template <glm::length_t C, glm::length_t R, std::floating_point T, glm::qualifier Q>
bool is_finite(const glm::mat<C, R, T, Q>& m) {
    for (glm::length_t c = 0; c < C; ++c)
        if (!is_finite(m[c])) return false;
    return true;
}

template <std::floating_point T>
bool is_finite_non_negative(T x) {
    return std::isfinite(x) && x >= T(0);
}

}  // namespace latticeskin
