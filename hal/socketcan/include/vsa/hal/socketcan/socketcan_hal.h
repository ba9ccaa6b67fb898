// SPDX-License-Identifier: Apache-2.0
#pragma once

// The `socketcan` HAL backend: three ODrive nodes (motor 1, motor 2, link encoder) on one
// SocketCAN interface, speaking CAN Simple. The protocol lives in OdriveMaster; this class only
// moves frames between it and a CanSocket and keeps the socket-level health.

#include <cstdint>
#include <memory>
#include <string>

#include "vsa/can/can_bus_config.h"
#include "vsa/can/odrive_master.h"
#include "vsa/hal/hal.h"
#include "vsa/hal/socketcan/can_socket.h"

namespace vsa {

/// Counters of the backend, cumulative since construction.
struct SocketCanHalStats {
  CanSocketStats socket;
  std::uint32_t frames_ignored = 0;  ///< frames the protocol dropped (malformed, not ours)
  std::uint64_t reads = 0;
  std::uint64_t stale_reads = 0;     ///< Read() returned without fresh estimates of every node
  std::uint64_t bus_off_events = 0;
};

class SocketCanHal final : public Hal {
 public:
  /// `config` must pass CheckConsistency (LoadCanBusConfig checks it); `setup` is what the master
  /// sets in the drives at bring-up (DriveSetupFor(actuator)).
  /// `plan`: the drives' firmware and settings bring-up checks (vsa/can/drive_settings.h).
  SocketCanHal(std::string iface, const CanBusConfig& config, const CanDriveSetup& setup,
               const DriveCheckPlan& plan = {});

  /// Opens the interface and brings the drives up (see OdriveMaster): bounded by
  /// master.bringup_timeout_s. False with `reason` (naming the node and what was wrong).
  bool Start(const char** reason) override;
  /// Waits up to master.read_timeout_s for fresh estimates of every node, then reports the latest.
  /// Health adds kHealthBusError (bus-off, error frames, socket errors since the last Read) and
  /// kHealthTxOverrun (a frame of the last Write could not be queued).
  void Read(Feedback* feedback) override;
  /// One Set_Input_Torque per motor (and state requests when `enable` changes). Never blocks.
  void Write(const MotorCommand& command) override;
  /// Zero torque and idle requests to the motors.
  void Stop() override;
  const char* Name() const override { return "socketcan"; }
  /// CAN frames carry no time: a reading's utime is when this side drained it, so its "age" would
  /// be this side's own read latency, not the drive's. No reading age is told on CAN.
  bool ReadingsKeepLoopPace() const override { return false; }

  /// Disarms the motors at once (Estop frames, ESTOP_REQUESTED on the drives).
  void Estop();

  const OdriveMaster& master() const { return master_; }
  SocketCanHalStats stats() const;

 private:
  void Drain(std::uint64_t now_us);
  void SendAll(const OdriveMaster::Frames& frames);

  std::string iface_;
  CanBusConfig config_;
  OdriveMaster master_;
  CanSocket socket_;
  std::uint32_t pending_health_ = 0;  ///< socket-level bits since the last Read
  bool bus_off_ = false;
  SocketCanHalStats counters_;
  std::string open_error_;
  char reason_[448] = {};
};

/// For the firmware application's backend registry (`--hal can --iface NAME`): the SocketCAN HAL
/// on `iface`, configured from the CAN bus config at `can_config_path`, the drives' limits from
/// `actuator`. nullptr with `error` set when the config cannot be read or is inconsistent. Start()
/// opens the interface.
std::unique_ptr<Hal> MakeSocketCanHal(const std::string& iface, const std::string& can_config_path,
                                      const ActuatorConfig& actuator, std::string* error);

}  // namespace vsa
