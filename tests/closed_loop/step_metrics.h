// SPDX-License-Identifier: Apache-2.0
#pragma once

// The C++ twin of vsa_host.metrics (settle_time, overshoot): one definition of a step's settle
// time and overshoot for the closed-loop tier and the host tools.

#include <cmath>
#include <cstddef>
#include <vector>

namespace vsa::testing {

/// A step from `start` to `target` has the band tol * |target - start|. Its settle time is the
/// first sample time after which |x - target| stays inside the band to the end of the record (the
/// sample after the last one outside it; the first sample if none is outside); -1 when the record
/// ends outside the band (it never settled) or is empty.
inline double SettleTime(const std::vector<double>& t_s, const std::vector<double>& x, double start,
                         double target, double tol) {
  if (t_s.empty() || t_s.size() != x.size()) return -1.0;
  const double band = tol * std::fabs(target - start);
  std::size_t first_inside = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::fabs(x[i] - target) > band) first_inside = i + 1;
  }
  return first_inside < x.size() ? t_s[first_inside] : -1.0;
}

/// The largest excursion beyond target, away from start, as a fraction of |target - start|.
inline double Overshoot(const std::vector<double>& x, double start, double target) {
  const double step = target - start;
  if (x.empty() || step == 0.0) return 0.0;
  double worst = 0.0;
  for (double v : x) worst = std::fmax(worst, (v - target) * (step > 0.0 ? 1.0 : -1.0));
  return worst / std::fabs(step);
}

}  // namespace vsa::testing
