// What the bake's reader (bake.cpp) and its writer (offline/src/bake_writer.cpp) share beyond
// latticeskin/character/bake.h: how arrays of vectors and matrices become scalars.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace latticeskin::character::bake_format {

// An array element as scalars: itself, or a glm vector's or matrix's components, which glm
// stores back to back.
template <class T>
struct Scalars {
    static_assert(std::is_arithmetic_v<T>);
    using type = T;
    static constexpr std::size_t count = 1;
};
template <glm::length_t L, class S, glm::qualifier Q>
struct Scalars<glm::vec<L, S, Q>> {
    using type = S;
    static constexpr std::size_t count = L;
};
template <glm::length_t C, glm::length_t R, class S, glm::qualifier Q>
struct Scalars<glm::mat<C, R, S, Q>> {
    using type = S;
    static constexpr std::size_t count = std::size_t(C) * R;
};

template <class T>
using scalar_t = typename Scalars<std::remove_const_t<T>>::type;

template <class T>
std::span<const scalar_t<T>> as_scalars(std::span<const T> values) {
    static_assert(sizeof(T) == sizeof(scalar_t<T>) * Scalars<T>::count);
    return {reinterpret_cast<const scalar_t<T>*>(values.data()), values.size() * Scalars<T>::count};
}
template <class T>
std::span<scalar_t<T>> as_scalars(std::span<T> values) {
    static_assert(sizeof(T) == sizeof(scalar_t<T>) * Scalars<T>::count);
    return {reinterpret_cast<scalar_t<T>*>(values.data()), values.size() * Scalars<T>::count};
}

// A joint's rest transform: translation, rotation (x, y, z, w as glTF stores it), scale.
inline constexpr std::size_t transform_floats = 10;

}  // namespace latticeskin::character::bake_format
