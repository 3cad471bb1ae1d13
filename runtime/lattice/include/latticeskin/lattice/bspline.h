// The uniform cubic B-spline basis of Eq. 1 and its derivative, for float and double.
#pragma once

namespace latticeskin::lattice {

// B0(s)=(1-s)^3/6, B1=(3s^3-6s^2+4)/6, B2=(-3s^3+3s^2+3s+1)/6, B3=s^3/6.
template <class T>
inline void bspline_basis(T s, T b[4]) {
    const T s2 = s * s, s3 = s2 * s, r = T(1) - s;
    b[0] = r * r * r * T(1.0 / 6.0);
    b[1] = T(0.5) * s3 - s2 + T(2.0 / 3.0);
    b[2] = T(-0.5) * s3 + T(0.5) * s2 + T(0.5) * s + T(1.0 / 6.0);
    b[3] = s3 * T(1.0 / 6.0);
}

// dB/ds: -(1-s)^2/2, (3s^2-4s)/2, (-3s^2+2s+1)/2, s^2/2.
template <class T>
inline void bspline_basis_derivative(T s, T d[4]) {
    const T s2 = s * s, r = T(1) - s;
    d[0] = T(-0.5) * r * r;
    d[1] = T(1.5) * s2 - T(2) * s;
    d[2] = T(-1.5) * s2 + s + T(0.5);
    d[3] = T(0.5) * s2;
}

}  // namespace latticeskin::lattice
