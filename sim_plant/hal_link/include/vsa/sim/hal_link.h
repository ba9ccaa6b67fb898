// SPDX-License-Identifier: Apache-2.0
#pragma once

// The plant's ports (vsa/sim/plant_io.h) as the control core's ports (vsa/control/io.h): for the
// LCM front end, whose wire carries the core's structs (vsa/hal/sim/plant_wire.h), and for
// in-process rigs that wire the plant straight to the controller (closed-loop tests, benches).
// A plant's readings carry no HAL health bits: the backend that carries them sets those.

#include "vsa/control/io.h"
#include "vsa/sim/plant_io.h"

namespace vsa::sim {

inline Feedback ToFeedback(const SensorReadings& readings) {
  Feedback fb;
  fb.utime = readings.utime_us;
  fb.motor1 = {readings.motor1.position_rad, readings.motor1.velocity_rad_per_s};
  fb.motor2 = {readings.motor2.position_rad, readings.motor2.velocity_rad_per_s};
  fb.link = {readings.link.position_rad, readings.link.velocity_rad_per_s};
  fb.motor1_torque_Nm = readings.motor1_torque_Nm;
  fb.motor2_torque_Nm = readings.motor2_torque_Nm;
  return fb;
}

inline DriveInput ToDriveInput(const MotorCommand& command) {
  DriveInput input{command.motor1_torque_Nm, command.motor2_torque_Nm, command.enable};
  if (command.motor2_mode == Motor2Mode::kPosition) {
    input.motor2_mode = DriveMode::kPosition;
    input.motor2_pos_rad = command.motor2_pos_rad;
    input.motor2_vel_ff_rad_per_s = command.motor2_vel_ff_rad_per_s;
  }
  return input;
}

}  // namespace vsa::sim
