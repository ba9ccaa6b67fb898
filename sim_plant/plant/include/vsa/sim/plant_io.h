// SPDX-License-Identifier: Apache-2.0
#pragma once

// The plant's own ports: what its drives are told (DriveInput) and what its sensors report
// (SensorReadings). The true state is PlantState (plant.h). The plant knows no HAL or bus: its
// front ends (the LCM server, the CAN drive bank) translate these to and from their wire.

#include <cstdint>

#include "vsa/sim/torque_drive.h"

namespace vsa::sim {

/// What the two drives are told to do. Motor 1 is always in torque mode; motor 2 in torque mode
/// or in the drive's position mode (target, velocity and torque feed-forward).
struct DriveInput {
  double motor1_torque_Nm = 0.0;  ///< at the gearbox output
  double motor2_torque_Nm = 0.0;  ///< on the ball-screw shaft; in position mode the torque feed-forward
  bool enable = false;            ///< false: both drives idle (zero torque)
  DriveMode motor2_mode = DriveMode::kTorque;
  double motor2_pos_rad = 0.0;            ///< position mode: the shaft's target
  double motor2_vel_ff_rad_per_s = 0.0;   ///< position mode: velocity feed-forward
};

/// One shaft as its encoder and the drive's estimator see it.
struct ShaftReading {
  double position_rad = 0.0;
  double velocity_rad_per_s = 0.0;
};

/// What the encoders and the drives' current sensors report at one instant.
struct SensorReadings {
  std::uint64_t utime_us = 0;     ///< plant time the measurement was taken, µs
  ShaftReading motor1;            ///< referred to the gearbox output
  ShaftReading motor2;            ///< the ball-screw shaft
  ShaftReading link;
  double motor1_torque_Nm = 0.0;  ///< applied by drive 1
  double motor2_torque_Nm = 0.0;  ///< applied by drive 2
};

}  // namespace vsa::sim
