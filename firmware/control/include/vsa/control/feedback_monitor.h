// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <cstdint>

#include "vsa/control/io.h"

namespace vsa {

/// What one cycle's feedback says about the world, before any estimate is made from it.
struct FeedbackCheck {
  bool fresh = false;       ///< utime advanced and the backend flags no stale/lost feedback
  bool finite = false;      ///< every number in it is finite (else nothing of it is used)
  std::uint32_t faults = 0; ///< FaultBit values to latch this cycle
};

/// Feedback freshness, NaN/Inf, drive and bus health. Feedback is fresh when its utime advanced
/// and health has neither kHealthFeedbackStale nor kHealthFeedbackLost; after feedback_timeout_s
/// without fresh feedback (counted in periods passed in) it reports kFaultFeedbackTimeout.
class FeedbackMonitor {
 public:
  FeedbackMonitor(double feedback_timeout_s, double drive_ready_timeout_s);

  /// `enabled`: the drives were commanded on last cycle (not-ready then counts against them).
  FeedbackCheck Check(const Feedback& feedback, double dt_s, bool enabled);
  /// Time since the last fresh feedback, s.
  double stale_s() const { return stale_s_; }
  /// Restarts the timeout (after faults are cleared).
  void Restart() { stale_s_ = 0.0; not_ready_s_ = 0.0; }

 private:
  double timeout_s_;
  double drive_ready_timeout_s_;
  std::uint64_t last_utime_ = 0;
  bool have_utime_ = false;
  double stale_s_ = 0.0;
  double not_ready_s_ = 0.0;
};

/// True when every floating-point field of the feedback is finite.
bool FeedbackIsFinite(const Feedback& feedback);

}  // namespace vsa
