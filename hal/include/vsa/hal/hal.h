// SPDX-License-Identifier: Apache-2.0
#pragma once

// The HAL: the control core's ports (vsa/control/io.h) implemented by a backend.

#include "vsa/control/io.h"

namespace vsa {

/// The boundary between the control core and the world. Taken by reference by the cycle:
/// Read -> core update -> Write. Backends: `sim` (the plant over LCM), `socketcan` (drives).
class Hal {
 public:
  virtual ~Hal() = default;
  /// Bring the bus/drives up; false with a reason when it cannot.
  virtual bool Start(const char** reason) = 0;
  /// Latest feedback; never blocks longer than the backend's configured timeout.
  virtual void Read(Feedback* feedback) = 0;
  /// Send this cycle's commands; must not block.
  virtual void Write(const MotorCommand& command) = 0;
  /// Leave the drives safe (zero torque / idle).
  virtual void Stop() = 0;
  virtual const char* Name() const = 0;
  /// Whether Feedback::utime keeps the pace of the loop's clock (the sum of the periods), so
  /// that a reading's age can be told (docs/design.md, Plausibility). The plant's readings carry
  /// its time, which the loop's follows in real time and in lockstep; a backend whose readings
  /// carry no time of their own (CAN: utime is when this side drained the frame) says false.
  virtual bool ReadingsKeepLoopPace() const { return true; }
};

}  // namespace vsa
