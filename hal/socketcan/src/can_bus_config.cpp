// SPDX-License-Identifier: Apache-2.0
#include "vsa/can/can_bus_config.h"

#include "vsa/can/odrive_protocol.h"

namespace vsa {
namespace {
// ODrive sets its cyclic messages in whole milliseconds (msg_rate_ms >= 1).
constexpr double kMaxCyclicRateHz = 1000.0;
}  // namespace

CanDriveSetup DriveSetupFor(const ActuatorConfig& actuator) {
  constexpr double kTwoPi = 6.283185307179586;
  const MotorConfig* motors[2] = {&actuator.motor1, &actuator.motor2};
  CanDriveSetup setup;
  for (int i = 0; i < 2; ++i) {
    setup.vel_limit_rev_per_s[i] = static_cast<float>(motors[i]->speed_limit_rad_per_s / kTwoPi);
    setup.current_limit_A[i] = static_cast<float>(motors[i]->torque_limit_Nm / motors[i]->torque_constant_Nm_per_A);
  }
  return setup;
}

ConfigError CheckConsistency(const CanBusConfig& c) {
  const int ids[3] = {c.nodes.motor1_node_id, c.nodes.motor2_node_id, c.nodes.link_node_id};
  const char* names[3] = {"nodes.motor1_node_id", "nodes.motor2_node_id", "nodes.link_node_id"};
  for (int i = 0; i < 3; ++i) {
    if (ids[i] > odrive::kMaxNodeId) {
      return {names[i], "a CAN Simple node id must be 1..62 (63 is the unaddressed id)"};
    }
    for (int j = 0; j < i; ++j) {
      if (ids[i] == ids[j]) return {names[i], "node ids must differ from one another"};
    }
  }
  const CanDrivesConfig& d = c.drives;
  if (d.heartbeat_rate_hz > kMaxCyclicRateHz) {
    return {"drives.heartbeat_rate_hz", "must be <= 1000 (ODrive sets message rates in whole ms)"};
  }
  if (d.encoder_rate_hz > kMaxCyclicRateHz) {
    return {"drives.encoder_rate_hz", "must be <= 1000 (ODrive sets message rates in whole ms)"};
  }
  if (d.torques_rate_hz > kMaxCyclicRateHz) {
    return {"drives.torques_rate_hz", "must be <= 1000 (ODrive sets message rates in whole ms), or 0 for off"};
  }
  const CanMasterConfig& m = c.master;
  const double heartbeat_period_s = 1.0 / d.heartbeat_rate_hz;
  if (m.heartbeat_timeout_s < 2.0 * heartbeat_period_s) {
    return {"master.heartbeat_timeout_s",
            "must span at least two heartbeat periods (>= 2 / drives.heartbeat_rate_hz)"};
  }
  if (m.bringup_timeout_s < 2.0 * heartbeat_period_s) {
    return {"master.bringup_timeout_s",
            "must span at least two heartbeat periods (>= 2 / drives.heartbeat_rate_hz): bring-up "
            "verifies the drives' states from their heartbeats"};
  }
  if (m.read_timeout_s >= m.heartbeat_timeout_s) {
    return {"master.read_timeout_s", "must be shorter than master.heartbeat_timeout_s"};
  }
  return {};
}

}  // namespace vsa
