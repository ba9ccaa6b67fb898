// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/spring_error.h"

#include <algorithm>
#include <cmath>

namespace vsa::sim {
namespace {

struct Accumulator {
  RelativeErrorStats stats;
  double sum_sq = 0.0;

  void Add(double e, double delta_rad, double x_r_m) {
    ++stats.compared;
    sum_sq += e * e;
    if (std::fabs(e) > stats.max_abs || stats.compared == 1) {
      stats.max_abs = std::fabs(e);
      stats.at_max = e;
      stats.max_delta_rad = delta_rad;
      stats.max_x_r_m = x_r_m;
    }
  }
  RelativeErrorStats Finish() const {
    RelativeErrorStats out = stats;
    out.rms = stats.compared > 0 ? std::sqrt(sum_sq / stats.compared) : 0.0;
    return out;
  }
};

}  // namespace

SpringErrorReport MeasureSpringError(const SpringModel& nominal, const SpringParams& p, const PlantSpring& truth,
                                     const SpringErrorSampling& sampling) {
  const int nx = std::max(2, sampling.x_r_points);
  const int nd = std::max(2, sampling.delta_points);
  SpringErrorReport report;
  report.tau_floor_Nm =
      sampling.tau_floor_fraction * static_cast<double>(p.n_leaves) * p.r_m * p.LeafForceLimit_N(p.x_r_min_m);
  Accumulator tau;
  Accumulator k;
  for (int i = 0; i < nx; ++i) {
    // The last node is x_r_max itself, not x_r_min + (nx - 1) dx, which may round past it.
    const double x_r_m = i == nx - 1 ? p.x_r_max_m : p.x_r_min_m + (p.x_r_max_m - p.x_r_min_m) * i / (nx - 1);
    const double delta_max_rad = nominal.DeltaMax(x_r_m);
    for (int j = 0; j < nd; ++j) {
      const double u = 2.0 * j / (nd - 1) - 1.0;
      const double delta_rad = u * delta_max_rad;
      ++report.points;
      const SpringState n = nominal.Evaluate(delta_rad, x_r_m);
      if (!n.valid) {
        ++report.invalid;
        continue;
      }
      const PlantSpringForces t = truth.Evaluate(delta_rad, x_r_m);
      k.Add(n.k_Nm_per_rad / t.k_Nm_per_rad - 1.0, delta_rad, x_r_m);
      if (std::fabs(t.tau_Nm) > report.tau_floor_Nm) tau.Add(n.tau_Nm / t.tau_Nm - 1.0, delta_rad, x_r_m);
    }
  }
  report.tau = tau.Finish();
  report.k = k.Finish();
  return report;
}

}  // namespace vsa::sim
