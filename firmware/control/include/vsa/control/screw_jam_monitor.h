// SPDX-License-Identifier: Apache-2.0
#pragma once

// A jammed ball screw (docs/design.md, Plausibility): the roller servo's reference runs away from
// the roller by more than error_m while motor 2 stands still, for time_s (a StillWindow). Pure logic.

#include "vsa/control/still_window.h"

namespace vsa {

class ScrewJamMonitor {
 public:
  /// error_m [m], time_s [s], still_rad_per_s: motor 2's mean speed below this counts as still.
  ScrewJamMonitor(double error_m, double time_s, double still_rad_per_s)
      : error_m_(error_m), still_(time_s, still_rad_per_s) {}

  void Reset() { still_.Reset(); }

  /// One cycle: error_m the reference minus where the roller is [m]; true once jammed.
  bool Update(double error_m, double q_m2_rad, double dt_s) {
    return still_.Update(error_m > error_m_ || error_m < -error_m_, q_m2_rad, dt_s);
  }

 private:
  double error_m_;
  StillWindow still_;
};

}  // namespace vsa
