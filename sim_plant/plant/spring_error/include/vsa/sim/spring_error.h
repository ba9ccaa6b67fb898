// SPDX-License-Identifier: Apache-2.0
#pragma once

// How far the firmware's nominal spring table is from the plant's truth (vsa spring error): the
// error a controller that trusts its table makes about T and k on a spring that is not nominal.

#include "vsa/sim/plant_spring.h"
#include "vsa/spring/spring_model.h"

namespace vsa::sim {

/// Where the envelope is sampled: x_r uniform over [x_r_min, x_r_max] (ends included) and, at each
/// x_r, delta uniform over [-delta_max, +delta_max] (odd counts include delta = 0), delta_max the
/// nominal model's DeltaMax(x_r) (the firmware's stress limit), both ends included.
struct SpringErrorSampling {
  int x_r_points = 81;
  int delta_points = 201;
  /// The relative error of T is undefined at delta = 0 (both are 0) and dominated by round-off
  /// near it: T is compared only where |T_truth| exceeds this fraction of the envelope's largest
  /// torque n r F_max(x_r_min) (the rule of vsa bench model's accuracy). k is compared everywhere.
  double tau_floor_fraction = 1e-3;
};

/// One output's relative error e = nominal / truth - 1 over the compared points.
struct RelativeErrorStats {
  int compared = 0;
  double max_abs = 0.0;    ///< max |e|
  double rms = 0.0;        ///< sqrt(mean e^2)
  double at_max = 0.0;     ///< e (signed) where |e| is largest
  double max_delta_rad = 0.0;  ///< where
  double max_x_r_m = 0.0;
};

struct SpringErrorReport {
  int points = 0;   ///< sampled
  int invalid = 0;  ///< where the nominal model answered valid: false (none expected inside the envelope)
  double tau_floor_Nm = 0.0;
  RelativeErrorStats tau;
  RelativeErrorStats k;
};

/// `nominal` (the firmware's table, or any SpringModel) against `truth` (the plant's spring) over
/// the envelope of `params` (the nominal spring's: its travel, its leaves' force limit).
/// Sampling counts below 2 are taken as 2.
SpringErrorReport MeasureSpringError(const SpringModel& nominal, const SpringParams& params, const PlantSpring& truth,
                                     const SpringErrorSampling& sampling = {});

}  // namespace vsa::sim
