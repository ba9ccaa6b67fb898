// SPDX-License-Identifier: Apache-2.0
#pragma once

// The CAN bus between the firmware and its three ODrive nodes. One YAML file
// (host_tools/config/can_bus.yaml) read by both ends: the firmware's SocketCAN HAL and the
// drive emulator, which configures its nodes from the `drives` section as one would set up
// real ODrives (heartbeat_msg_rate_ms, encoder_msg_rate_ms, watchdog_timeout, ...).

#include "vsa/config/actuator_config.h"
#include "vsa/config/field_rule.h"

namespace vsa {

/// Node ids on the bus (CAN Simple `node_id`, 1..62).
struct CanNodesConfig {
  int motor1_node_id = 1;  ///< motor 1, positions at the gearbox output
  int motor2_node_id = 2;  ///< motor 2, the ball-screw shaft
  int link_node_id = 3;    ///< the link encoder: estimates and heartbeats only

  template <typename V> void Visit(V& v) {
    v.Field("motor1_node_id", &motor1_node_id, FieldRule::kCount);
    v.Field("motor2_node_id", &motor2_node_id, FieldRule::kCount);
    v.Field("link_node_id", &link_node_id, FieldRule::kCount);
  }
};

/// How the drives are configured: their cyclic messages and watchdog.
struct CanDrivesConfig {
  double heartbeat_rate_hz = 10.0;   ///< Heartbeat (ODrive heartbeat_msg_rate_ms = 100)
  double encoder_rate_hz = 1000.0;   ///< Get_Encoder_Estimates (encoder_msg_rate_ms = 1)
  double torques_rate_hz = 100.0;    ///< Get_Torques (torques_msg_rate_ms = 10); 0 = off
  double watchdog_timeout_s = 0.1;   ///< Set_Input_Torque silence before a drive disarms (axis.config.watchdog_timeout)

  template <typename V> void Visit(V& v) {
    v.Field("heartbeat_rate_hz", &heartbeat_rate_hz, FieldRule::kPositive);
    v.Field("encoder_rate_hz", &encoder_rate_hz, FieldRule::kPositive);
    v.Field("torques_rate_hz", &torques_rate_hz, FieldRule::kNonNegative);
    v.Field("watchdog_timeout_s", &watchdog_timeout_s, FieldRule::kPositive);
  }
};

/// The firmware's side: how long it waits and when it gives a node up.
struct CanMasterConfig {
  double heartbeat_timeout_s = 0.5;  ///< no heartbeat (or no estimate) for this long: node lost
  double bringup_timeout_s = 2.0;    ///< Start() gives up after this
  double read_timeout_s = 0.0008;    ///< Read() waits at most this for fresh estimates of every node

  template <typename V> void Visit(V& v) {
    v.Field("heartbeat_timeout_s", &heartbeat_timeout_s, FieldRule::kPositive);
    v.Field("bringup_timeout_s", &bringup_timeout_s, FieldRule::kPositive);
    v.Field("read_timeout_s", &read_timeout_s, FieldRule::kNonNegative);
  }
};

/// The whole CAN bus section.
struct CanBusConfig {
  CanNodesConfig nodes;
  CanDrivesConfig drives;
  CanMasterConfig master;

  template <typename V> void Visit(V& v) {
    v.Section("nodes", &nodes);
    v.Section("drives", &drives);
    v.Section("master", &master);
  }
};

/// What the master configures in each motor's drive at bring-up, in the drive's units (CAN Simple
/// Set_Limits): index 0 motor 1 (at the gearbox output), 1 motor 2 (the ball-screw shaft). Zero
/// limits: none sent (the drive keeps its own).
struct CanDriveSetup {
  float vel_limit_rev_per_s[2] = {0.0f, 0.0f};  ///< controller.config.vel_limit
  float current_limit_A[2] = {0.0f, 0.0f};      ///< motor.config.current_lim
};

/// The drive setup an actuator asks for: each motor's speed limit as the velocity limit, its torque
/// limit through its torque constant as the current limit (both referred as the drive sees the
/// shaft: motor 1 at the gearbox output, where the actuator config states its torque constant).
CanDriveSetup DriveSetupFor(const ActuatorConfig& actuator);

/// Cross-field checks (distinct node ids, timeouts longer than the periods they watch, ...).
ConfigError CheckConsistency(const CanBusConfig& config);

}  // namespace vsa
