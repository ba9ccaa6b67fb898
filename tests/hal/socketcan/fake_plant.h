// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "vsa/can_drives/drive_bank.h"

namespace vsa::testing_can {

/// A plant with trivial, known dynamics: each motor a unit inertia driven by its torque, the
/// link rigidly on motor 1. Records what the drives asked of it.
class FakePlant final : public DrivenPlant {
 public:
  void Step(double dt_s, const sim::DriveInput& command) override {
    last_command = command;
    ++steps;
    time_s += dt_s;
    v1 += command.motor1_torque_Nm * dt_s;
    v2 += command.motor2_torque_Nm * dt_s;
    q1 += v1 * dt_s;
    q2 += v2 * dt_s;
  }
  sim::SensorReadings Sense() override {
    sim::SensorReadings fb;
    fb.motor1 = {q1, v1};
    fb.motor2 = {q2, v2};
    fb.link = {q1 + link_offset_rad, v1};
    fb.motor1_torque_Nm = last_command.motor1_torque_Nm;
    fb.motor2_torque_Nm = last_command.motor2_torque_Nm;
    return fb;
  }

  void SetDriveLimits(int motor, double vel_limit_rad_per_s, double current_limit_A) override {
    vel_limit_rad_per_s_set[motor] = vel_limit_rad_per_s;
    current_limit_A_set[motor] = current_limit_A;
    ++limits_set[motor];
  }
  std::uint32_t DriveError(int motor) const override { return drive_error[motor]; }
  void ClearDriveErrors(int motor) override { drive_error[motor] = 0; }

  sim::DriveInput last_command;
  int limits_set[2] = {0, 0};
  double vel_limit_rad_per_s_set[2] = {0.0, 0.0};
  double current_limit_A_set[2] = {0.0, 0.0};
  std::uint32_t drive_error[2] = {0, 0};  ///< what the drive models report (set by a test)
  int steps = 0;
  double time_s = 0.0;
  double q1 = 0.25, v1 = 0.0, q2 = -1.5, v2 = 0.0;
  double link_offset_rad = 0.01;
};

}  // namespace vsa::testing_can
