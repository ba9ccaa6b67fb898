// SPDX-License-Identifier: Apache-2.0
#pragma once

// The control core's ports: what it reads each cycle (Feedback) and what it asks of the drives
// (MotorCommand). The core owns them; every HAL backend fills and takes them (vsa/hal/hal.h).

#include <cstdint>

namespace vsa {

/// One shaft as its encoder and drive report it.
struct AxisFeedback {
  double position_rad = 0.0;
  double velocity_rad_per_s = 0.0;
};

/// Bits of Feedback::health. Zero means all is well.
enum HealthBit : std::uint32_t {
  kHealthFeedbackStale = 1u << 0,  ///< no new feedback this cycle (late, or lost frames)
  kHealthFeedbackLost = 1u << 1,   ///< no feedback for longer than the backend's timeout
  kHealthDriveFault = 1u << 2,     ///< a drive reports an error; see drive_error
  kHealthDriveNotReady = 1u << 3,  ///< a drive is not in closed-loop control
  kHealthBusError = 1u << 4,       ///< bus-off, error frames, socket errors
  kHealthTxOverrun = 1u << 5,      ///< a command could not be sent this cycle
};

/// What the world reports once a cycle: the same struct whatever the backend.
/// Motor 1 is referred to the gearbox output; motor 2 is the ball-screw shaft.
struct Feedback {
  std::uint64_t utime = 0;        ///< time the measurement was taken, µs (backend's clock)
  AxisFeedback motor1;
  AxisFeedback motor2;
  AxisFeedback link;
  double motor1_torque_Nm = 0.0;  ///< torque the drive reports it applies
  double motor2_torque_Nm = 0.0;
  std::uint32_t health = 0;       ///< HealthBit flags
  std::uint32_t drive_error[3] = {0, 0, 0};  ///< each node's own error bits (motor1, motor2, link)
  std::uint32_t frames_ignored = 0;  ///< malformed / unknown input the backend dropped (cumulative)
  /// A drive sent more than one reading since the last cycle (this side was late): the readings
  /// used are not the next after the last ones, so not one period apart. Not a health problem of
  /// the drives (no HealthBit): what the plausibility monitor must not difference across.
  bool readings_skipped = false;
};

/// How motor 2's drive is run (control.roller_servo).
enum class Motor2Mode : std::uint8_t {
  kTorque = 0,    ///< the host closes the roller loop: motor2_torque_Nm is the torque to apply
  kPosition = 1,  ///< the drive closes it (its position mode): motor2_pos_rad with the velocity
                  ///< feed-forward, and motor2_torque_Nm as the torque feed-forward
};

/// What the control core asks of the drives once a cycle.
struct MotorCommand {
  double motor1_torque_Nm = 0.0;
  double motor2_torque_Nm = 0.0;  ///< torque mode: the torque; position mode: the torque feed-forward
  bool enable = false;  ///< false: drives idle (zero torque, no closed loop)
  Motor2Mode motor2_mode = Motor2Mode::kTorque;
  double motor2_pos_rad = 0.0;           ///< position mode: motor 2's shaft target
  double motor2_vel_ff_rad_per_s = 0.0;  ///< position mode: velocity feed-forward
};

}  // namespace vsa
