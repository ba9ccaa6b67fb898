// SPDX-License-Identifier: Apache-2.0
#pragma once

// A correction of the nominal spring fitted on the actuator (vsa calibrate spring): the truth is
// T(delta, x_r) = c T_nominal(delta, x_r + o), k likewise (docs/calibration-spring.md). The table
// generator builds an identified table from it and the firmware's table loader checks one against
// it: the one definition of the correction, its range and its stress scale for both.

#include <cmath>

namespace vsa {

struct SpringCorrection {
  double stiffness_factor = 1.0;  ///< c: the leaves' E h^3 over the nominal (their mean)
  double roller_offset_m = 0.0;   ///< o: the rollers stand at x_r + o
  /// How much more root stress per deflection the real leaves may have than the model with E
  /// scaled by c: c for a stiffer modulus, c^(1/3) for thicker leaves (sigma ~ E h y); the larger.
  double StressScale() const {
    const double third = std::cbrt(stiffness_factor);
    return stiffness_factor > third ? stiffness_factor : third;
  }
};

/// The range a correction is accepted in (the generator, the loader).
inline constexpr double kSpringCorrectionFactorMin = 0.5;
inline constexpr double kSpringCorrectionFactorMax = 2.0;
inline constexpr double kSpringCorrectionOffsetMax_m = 0.002;

}  // namespace vsa
