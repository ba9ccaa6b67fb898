// SPDX-License-Identifier: Apache-2.0
#pragma once

// The firmware's protocol logic (OdriveMaster) and the drive emulator (DriveBank) joined by an
// in-process "bus" with a simulated clock: the whole CAN Simple conversation, deterministic,
// without sockets. Frames are delivered in order, every one to the other side.

#include <cstdint>
#include <vector>

#include "fake_plant.h"
#include "vsa/can/odrive_master.h"
#include "vsa/can_drives/drive_bank.h"

namespace vsa::testing_can {

/// The bus of the host-side roller servo: every node's estimates at the encoder rate, Get_Torques
/// at 100 Hz (the tests written for torque control on both motors count on these).
inline CanBusConfig TorqueModeBus() {
  CanBusConfig c;
  c.drives.motor2_encoder_rate_hz = c.drives.encoder_rate_hz;
  c.drives.torques_rate_hz = 100.0;
  return c;
}

class InProcessBus {
 public:
  explicit InProcessBus(const CanBusConfig& config, DriveTiming timing = DriveTiming::kLockstep,
                        double step_s = 0.001, const CanDriveSetup& setup = {})
      : config_(config), master(config, setup), bank(config, timing, step_s, &plant) {
    bank.Reset(now_us);
  }

  /// Delivers the master's frames to the drives, and whatever they answer back.
  void ToDrives(const OdriveMaster::Frames& frames) {
    for (const CanFrame& f : frames) {
      if (record) sent_by_master.push_back(f);
      if (drop_to_drives) continue;
      DriveFrames out;
      bank.OnFrame(f, now_us, &out);
      ToMaster(out);
    }
  }
  void ToMaster(const DriveFrames& frames) {
    for (const CanFrame& f : frames) master.OnFrame(f, now_us);
  }
  /// Lets `dt_us` pass: the drives' time-driven behaviour (heartbeats, watchdogs) runs.
  void Pass(std::uint64_t dt_us) {
    now_us += dt_us;
    DriveFrames out;
    bank.Advance(now_us, &out);
    ToMaster(out);
  }
  /// Runs bring-up in steps of `poll_us`, at most `max_steps`.
  OdriveMaster::BringupStatus BringUp(std::uint64_t poll_us = 1000, int max_steps = 100000) {
    master.BeginBringup(now_us);
    for (int i = 0; i < max_steps; ++i) {
      OdriveMaster::Frames frames;
      const auto status = master.StepBringup(now_us, &frames);
      ToDrives(frames);
      if (status != OdriveMaster::BringupStatus::kRunning) return status;
      Pass(poll_us);
    }
    return OdriveMaster::BringupStatus::kRunning;
  }
  /// One firmware cycle: Write(command), the drives answer, time passes, Read().
  Feedback Cycle(const MotorCommand& command, std::uint64_t period_us = 1000) {
    OdriveMaster::Frames frames;
    master.Command(command, now_us, &frames);
    ToDrives(frames);
    Pass(period_us);
    Feedback fb;
    master.Fill(now_us, &fb);
    return fb;
  }

  CanBusConfig config_;
  std::uint64_t now_us = 1000000;
  FakePlant plant;
  OdriveMaster master;
  DriveBank bank;
  bool drop_to_drives = false;  ///< the master's frames are lost (cable cut one way)
  bool record = true;           ///< keep what the master sent in sent_by_master
  std::vector<CanFrame> sent_by_master;
};

}  // namespace vsa::testing_can
