// SPDX-License-Identifier: Apache-2.0
#pragma once

// A jammed ball screw (docs/design.md, Plausibility): the roller servo's reference runs away from
// the roller by more than error_m while motor 2 stands still, for time_s. Judged from motor 2's
// angle over the window, not its velocity estimate (too noisy at standstill). Pure logic.

namespace vsa {

class ScrewJamMonitor {
 public:
  /// error_m [m], time_s [s], still_rad_per_s: motor 2's mean speed below this counts as still.
  ScrewJamMonitor(double error_m, double time_s, double still_rad_per_s)
      : error_m_(error_m), time_s_(time_s), still_rad_per_s_(still_rad_per_s) {}

  void Reset() { window_s_ = -1.0; }

  /// One cycle: error_m the reference minus where the roller is [m]; true once jammed.
  bool Update(double error_m, double q_m2_rad, double dt_s) {
    if (!(error_m > error_m_ || error_m < -error_m_)) {
      window_s_ = -1.0;
      return false;
    }
    if (window_s_ < 0.0) {
      window_s_ = 0.0;
      window_q_m2_rad_ = q_m2_rad;
      return false;
    }
    window_s_ += dt_s;
    if (window_s_ < time_s_) return false;
    const double moved = q_m2_rad - window_q_m2_rad_;
    if ((moved < 0.0 ? -moved : moved) < still_rad_per_s_ * window_s_) return true;
    window_s_ = 0.0;  // it moves: behind, not jammed; a new window from here
    window_q_m2_rad_ = q_m2_rad;
    return false;
  }

 private:
  double error_m_;
  double time_s_;
  double still_rad_per_s_;
  double window_s_ = -1.0;
  double window_q_m2_rad_ = 0.0;
};

}  // namespace vsa
