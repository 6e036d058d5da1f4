// sin and cos of the joint angles, without a library call.
//
// Every revolute joint's frame needs sin q and cos q each evaluation (30 of
// them on the Stewart platform); glibc's sincos took 9% of an ICTM
// evaluation. Here: reduction by pi/2 in three parts (Cody-Waite,
// exact for |q| < 1e8) and Cephes' minimax polynomials on [-pi/4, pi/4],
// within about 1 ulp of the correctly rounded value (tests/sim/test_sincos.cpp).
// The code has no branch, so sin_cos_all runs it across all joint angles in
// vector registers. Beyond |q| >= 1e8, or NaN, it defers to std::sin/cos.
// Odd and even exactly: sin(-q) = -sin(q), cos(-q) = cos(q).
#pragma once

#include <cmath>

#include "sim/math/spatial.hpp"

namespace loopsim {

namespace detail {
constexpr double kTwoOverPi = 0.63661977236758134308;
// pi/2 = kPio2a + kPio2b + kPio2c; kPio2a and kPio2b have 26-bit mantissas,
// so k * kPio2a and k * kPio2b are exact for |k| < 2^26.
constexpr double kPio2a = 2.0 * 7.85398125648498535156e-1;
constexpr double kPio2b = 2.0 * 3.77489470793079817668e-8;
constexpr double kPio2c = 2.0 * 2.69515142907905952645e-15;
constexpr double kRoundMagic = 6755399441055744.0;  // 1.5 * 2^52: x + it - it rounds x to an integer
constexpr double kTrigMax = 1e8;

LOOPSIM_INLINE void sin_cos_reduced(double x, double& s, double& c) {
  const double k = (x * kTwoOverPi + kRoundMagic) - kRoundMagic;  // nearest quadrant
  const double z = ((x - k * kPio2a) - k * kPio2b) - k * kPio2c;  // |z| <= pi/4
  const double zz = z * z;
  const double sp =
      z + z * zz *
              (((((1.58962301576546568060e-10 * zz - 2.50507477628578072866e-8) * zz + 2.75573136213857245213e-6) * zz -
                 1.98412698295895385996e-4) * zz + 8.33333333332211858878e-3) * zz - 1.66666666666666307295e-1);
  const double cp =
      1.0 - 0.5 * zz +
      zz * zz *
          (((((-1.13585365213876817300e-11 * zz + 2.08757008419747316778e-9) * zz - 2.75573141792967388112e-7) * zz +
             2.48015872888517045348e-5) * zz - 1.38888888888730564116e-3) * zz + 4.16666666666665929218e-2);
  // quadrant k mod 4 as m = k - 4 round(k / 4) in {-2, -1, 0, 1, 2} (+-2 both quadrant 2)
  const double m = k - 4.0 * ((k * 0.25 + kRoundMagic) - kRoundMagic);
  const bool odd = m * m == 1.0;
  const double sa = odd ? cp : sp, ca = odd ? sp : cp;
  s = (m < 0.0 || m > 1.5) ? -sa : sa;   // quadrants 2, 3
  c = (m > 0.5 || m < -1.5) ? -ca : ca;  // quadrants 1, 2
}
}  // namespace detail

LOOPSIM_INLINE void sin_cos(double x, double& s, double& c) {
  if (std::abs(x) < detail::kTrigMax) {
    detail::sin_cos_reduced(x, s, c);
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

// s[i], c[i] = sin x[i], cos x[i] for i < n, the same values as sin_cos.
template <int n>
LOOPSIM_INLINE void sin_cos_all(const double* x, double* s, double* c) {
  for (int i = 0; i < n; ++i) detail::sin_cos_reduced(x[i], s[i], c[i]);
  for (int i = 0; i < n; ++i)
    if (!(std::abs(x[i]) < detail::kTrigMax)) {
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
}

}  // namespace loopsim
