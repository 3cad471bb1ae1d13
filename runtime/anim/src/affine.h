// The matrix kernels of the per-frame path, inline so that local_to_model and the skinning
// matrices loop without calls. x86 SSE (FMA when the build has it), plain glm elsewhere.
#pragma once

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include "latticeskin/anim/transform.h"

namespace latticeskin::anim::detail {

#if defined(__SSE2__)
inline __m128 multiply_add(__m128 a, __m128 b, __m128 c) {
#if defined(__FMA__)
    return _mm_fmadd_ps(a, b, c);
#else
    return _mm_add_ps(_mm_mul_ps(a, b), c);
#endif
}

// a * b for affine matrices (b's bottom row is taken as 0 0 0 1).
inline void affine_multiply(const glm::mat4& a, const glm::mat4& b, glm::mat4& out) {
    const __m128 a0 = _mm_loadu_ps(&a[0][0]);
    const __m128 a1 = _mm_loadu_ps(&a[1][0]);
    const __m128 a2 = _mm_loadu_ps(&a[2][0]);
    const __m128 a3 = _mm_loadu_ps(&a[3][0]);
    for (int c = 0; c < 4; ++c) {
        __m128 column = _mm_mul_ps(a0, _mm_set1_ps(b[c].x));
        column = multiply_add(a1, _mm_set1_ps(b[c].y), column);
        column = multiply_add(a2, _mm_set1_ps(b[c].z), column);
        if (c == 3) column = _mm_add_ps(column, a3);
        _mm_storeu_ps(&out[c][0], column);
    }
}
#else
inline void affine_multiply(const glm::mat4& a, const glm::mat4& b, glm::mat4& out) {
    const glm::mat4 left = a, right = b;  // out may be a or b
    for (int c = 0; c < 4; ++c) {
        glm::vec4 column = left[0] * right[c].x + left[1] * right[c].y + left[2] * right[c].z;
        if (c == 3) column += left[3];
        out[c] = column;
    }
}
#endif

// T * R * S (the rotation is assumed unit length).
inline void compose(const Transform& transform, glm::mat4& out) {
    const glm::quat& q = transform.rotation;
    const float x2 = q.x + q.x, y2 = q.y + q.y, z2 = q.z + q.z;
    const float xx = q.x * x2, xy = q.x * y2, xz = q.x * z2;
    const float yy = q.y * y2, yz = q.y * z2, zz = q.z * z2;
    const float wx = q.w * x2, wy = q.w * y2, wz = q.w * z2;
    const glm::vec3& s = transform.scale;
    out[0] = glm::vec4((1.0f - (yy + zz)) * s.x, (xy + wz) * s.x, (xz - wy) * s.x, 0.0f);
    out[1] = glm::vec4((xy - wz) * s.y, (1.0f - (xx + zz)) * s.y, (yz + wx) * s.y, 0.0f);
    out[2] = glm::vec4((xz + wy) * s.z, (yz - wx) * s.z, (1.0f - (xx + yy)) * s.z, 0.0f);
    out[3] = glm::vec4(transform.translation, 1.0f);
}

}  // namespace latticeskin::anim::detail
