// SPDX-License-Identifier: Apache-2.0
#pragma once

// "A condition has held for a window and the shaft barely moved in it": judged from the angle
// moved over the window, not from a velocity estimate (too noisy at the low speeds it tells
// apart). Homing's back-off (motor 2 at rest) and the screw jam monitor both ask it. Pure logic.

namespace vsa {

class StillWindow {
 public:
  /// window_s [s]; still_rad_per_s: a mean speed below this over the window counts as still.
  StillWindow(double window_s, double still_rad_per_s) : window_s_(window_s), still_rad_per_s_(still_rad_per_s) {}

  void Reset() { held_s_ = -1.0; }

  /// One cycle: true once `holds` has held for the whole window with the shaft still in it. A
  /// window in which it moved starts a new one from here; `holds` false resets.
  bool Update(bool holds, double q_rad, double dt_s) {
    if (!holds) {
      held_s_ = -1.0;
      return false;
    }
    if (held_s_ < 0.0) {
      held_s_ = 0.0;
      window_q_rad_ = q_rad;
      return false;
    }
    held_s_ += dt_s;
    if (held_s_ < window_s_) return false;
    const double moved = q_rad - window_q_rad_;
    if ((moved < 0.0 ? -moved : moved) < still_rad_per_s_ * held_s_) return true;
    held_s_ = 0.0;
    window_q_rad_ = q_rad;
    return false;
  }

 private:
  double window_s_;
  double still_rad_per_s_;
  double held_s_ = -1.0;
  double window_q_rad_ = 0.0;
};

}  // namespace vsa
