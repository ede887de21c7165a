#pragma once

// sin(θ + d) and cos(θ + d) from sin θ and cos θ by angle addition, with sin d and cos d from
// their Taylor series when the step d is small: what an RK4 stage needs at an angle a fraction
// of a step away from one whose sine and cosine are known. A few multiplications instead of a
// libm call; within about one unit in the last place of std::sin/std::cos (their own accuracy;
// tests/core/model/sin_cos_shift_test.cpp checks it against long double). Used by Rk4Step and by
// the controller's horizons (core/README.md, "Performance"). Pure computation, real-time safe.

#include <cmath>

namespace hsc::core {

/// Steps |d| up to this use the series (truncation below 1e-19, under a hundredth of an ulp).
inline constexpr double kSinCosShiftSeriesLimit = 0.25;

/// sin d by its Taylor series to d¹³, for |d| ≤ kSinCosShiftSeriesLimit; d2 = d².
inline double SinOfSmall(double d, double d2) {
  return d * (1.0 - d2 * (1.0 / 6.0) *
                        (1.0 - d2 * (1.0 / 20.0) *
                                   (1.0 - d2 * (1.0 / 42.0) *
                                              (1.0 - d2 * (1.0 / 72.0) *
                                                         (1.0 - d2 * (1.0 / 110.0) *
                                                                    (1.0 - d2 * (1.0 / 156.0)))))));
}

/// cos d by its Taylor series to d¹², for |d| ≤ kSinCosShiftSeriesLimit; d2 = d².
inline double CosOfSmall(double d2) {
  return 1.0 -
         d2 * 0.5 *
             (1.0 -
              d2 * (1.0 / 12.0) *
                  (1.0 - d2 * (1.0 / 30.0) *
                             (1.0 - d2 * (1.0 / 56.0) *
                                        (1.0 - d2 * (1.0 / 90.0) * (1.0 - d2 * (1.0 / 132.0))))));
}

/// sin and cos of θ + d from s = sin θ and c = cos θ: angle addition with the series above, and
/// std::sin/std::cos of θ + d for a larger (or not finite) step.
inline void ShiftSinCos(double theta, double s, double c, double d, double* s_out, double* c_out) {
  if (std::abs(d) <= kSinCosShiftSeriesLimit) {
    const double d2 = d * d;
    const double sin_d = SinOfSmall(d, d2);
    const double cos_d = CosOfSmall(d2);
    *s_out = s * cos_d + c * sin_d;
    *c_out = c * cos_d - s * sin_d;
  } else {
    *s_out = std::sin(theta + d);
    *c_out = std::cos(theta + d);
  }
}

}  // namespace hsc::core
