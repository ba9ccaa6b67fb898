// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the bus master's protocol logic (vsa::odrive_master) fed an arbitrary
// sequence of received frames, bring-up steps, cycles and stops, each at a time stamp the input
// advances (a monotonic clock, as the HAL's).
//
// Each step is 16 bytes: op, 2 bytes time advance [us], 4 bytes CAN id, length, 8 data bytes.
// Op (low 3 bits): 0-3 a received frame (bit 7 clear: an 11-bit data frame, so most frames are
// plausible; set: the id as given, flags and all), 4 Fill, 5 Command (enable = bit 3, the torques
// the two data floats, NaN and all), 6 StepBringup, 7 BeginBringup / StopFrames / EstopFrames.
//
// The first byte's low bit: the master with the drive settings check (Get_Version, RxSdo reads) or
// without. Invariants: no crash or sanitizer report; every frame received is counted once (accepted or
// ignored); the Feedback it fills has no NaN or infinity, only known health bits, and drive
// errors that are its nodes' (a heartbeat's bits, alone or with its latest Get_Error's); the
// frames it asks to send fit their list, are standard frames to its own nodes with at most 8
// bytes, and carry finite torques.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_input.h"
#include "vsa/can/odrive_master.h"

namespace {

using namespace vsa;
using odrive::Cmd;

constexpr std::uint32_t kKnownHealth = kHealthFeedbackStale | kHealthFeedbackLost | kHealthDriveFault |
                                       kHealthDriveNotReady | kHealthBusError | kHealthTxOverrun;

bool Finite(const AxisFeedback& a) { return std::isfinite(a.position_rad) && std::isfinite(a.velocity_rad_per_s); }

void CheckSent(const OdriveMaster& master, const OdriveMaster::Frames& out) {
  VSA_FUZZ_CHECK(!out.dropped);
  VSA_FUZZ_CHECK(out.count >= 0 && out.count <= OdriveMaster::kMaxFramesPerStep);
  for (const CanFrame& f : out) {
    VSA_FUZZ_CHECK((f.id & (kCanEffFlag | kCanErrFlag)) == 0);
    VSA_FUZZ_CHECK(f.len <= kCanMaxLen);
    const std::uint8_t node = odrive::NodeOf(f.id);
    bool ours = false;
    for (int i = 0; i < kCanNodeCount; ++i) ours = ours || master.node(i).node_id == node;
    VSA_FUZZ_CHECK(ours);
    if ((f.id & kCanRtrFlag) != 0) {
      VSA_FUZZ_CHECK(odrive::IsRequest(f, Cmd::kHeartbeat) || odrive::IsRequest(f, Cmd::kGetVersion));
      continue;
    }
    odrive::RxSdo sdo;
    if (odrive::Decode(f, &sdo) == odrive::DecodeStatus::kOk) VSA_FUZZ_CHECK(sdo.opcode == odrive::RxSdo::kRead);
    odrive::SetInputTorque torque;
    if (odrive::Decode(f, &torque) == odrive::DecodeStatus::kOk) VSA_FUZZ_CHECK(std::isfinite(torque.torque_Nm));
  }
}

// The drive check of the defaults, with endpoint ids 1.. in order and each setting's natural type
// (the shipped endpoint file's ids differ: the fuzzer needs no file).
DriveCheckPlan Plan(const CanBusConfig& config) {
  CanDriveSetup setup;
  setup.vel_limit_rev_per_s[0] = 3.0f;
  setup.vel_limit_rev_per_s[1] = 95.0f;
  setup.current_limit_A[0] = setup.current_limit_A[1] = 10.0f;
  const RequiredDriveSettings required = RequiredSettings(config, setup);
  DriveCheckPlan plan;
  plan.enabled = true;
  plan.fw_minor = 6;
  plan.fw_revision = 10;
  for (int i = 0; i < required.count; ++i) {
    const bool is_float = std::strstr(required.items[i].path, "scale") != nullptr ||
                          std::strstr(required.items[i].path, "timeout") != nullptr ||
                          std::strstr(required.items[i].path, "vel_limit") != nullptr;
    plan.items[plan.count++] = DriveSettingCheck{required.items[i], static_cast<std::uint16_t>(i + 1),
                                                 is_float ? EndpointType::kFloat : EndpointType::kUint32};
  }
  return plan;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const CanBusConfig config;  // the defaults (config/can_bus.yaml's values)
  static const DriveCheckPlan plan = Plan(config);
  // The first byte picks the master: with the drive check (the firmware's) or without.
  const bool checked = size > 0 && (data[0] & 1u) != 0;
  OdriveMaster master(config, CanDriveSetup{}, checked ? plan : DriveCheckPlan{});
  vsa::fuzz::Input in(data, size);
  std::uint64_t now_us = 1'000'000;
  std::uint64_t received = 0;
  OdriveMaster::Frames out;
  while (!in.empty()) {
    const std::uint8_t op = in.U8();
    now_us += in.U16();
    CanFrame frame;
    frame.id = in.U32();
    frame.len = in.U8();
    in.Bytes(frame.data, sizeof frame.data);
    out.Clear();
    switch (op & 7u) {
      case 0: case 1: case 2: case 3:
        if ((op & 0x80u) == 0) frame.id &= kCanSffMask;
        master.OnFrame(frame, now_us);
        ++received;
        break;
      case 4: {
        Feedback fb;
        master.Fill(now_us, &fb);
        VSA_FUZZ_CHECK(Finite(fb.motor1) && Finite(fb.motor2) && Finite(fb.link));
        VSA_FUZZ_CHECK(std::isfinite(fb.motor1_torque_Nm) && std::isfinite(fb.motor2_torque_Nm));
        VSA_FUZZ_CHECK((fb.health & ~kKnownHealth) == 0);
        VSA_FUZZ_CHECK(fb.utime <= now_us);
        VSA_FUZZ_CHECK(fb.frames_ignored == master.frames_ignored());
        for (int i = 0; i < kCanNodeCount; ++i) {
          // What the node reported: its heartbeat's bits, or those and its Get_Error's (0: superseded).
          const CanNodeView& n = master.node(i);
          const std::uint32_t reported =
              n.heartbeat.axis_error | n.error_status.active_errors | n.error_status.disarm_reason;
          VSA_FUZZ_CHECK(fb.drive_error[i] == 0 || fb.drive_error[i] == n.heartbeat.axis_error ||
                         fb.drive_error[i] == reported);
        }
        VSA_FUZZ_CHECK(!master.HaveFreshEstimates());  // Fill consumes them
        break;
      }
      case 5: {
        float tau1, tau2;
        std::memcpy(&tau1, frame.data, sizeof tau1);
        std::memcpy(&tau2, frame.data + 4, sizeof tau2);
        master.Command(MotorCommand{static_cast<double>(tau1), static_cast<double>(tau2), (op & 8u) != 0}, now_us, &out);
        VSA_FUZZ_CHECK(master.closed_loop_requested() == ((op & 8u) != 0));
        break;
      }
      case 6: {
        const OdriveMaster::BringupStatus status = master.StepBringup(now_us, &out);
        const std::size_t failure = std::strlen(master.bringup_failure());
        VSA_FUZZ_CHECK(failure < 320);
        VSA_FUZZ_CHECK((status == OdriveMaster::BringupStatus::kFailed) == (failure > 0));
        break;
      }
      default:
        switch ((op >> 3) % 3u) {
          case 0: master.BeginBringup(now_us); break;
          case 1: master.StopFrames(&out); VSA_FUZZ_CHECK(!master.closed_loop_requested()); break;
          default: master.EstopFrames(&out); VSA_FUZZ_CHECK(!master.closed_loop_requested()); break;
        }
        break;
    }
    CheckSent(master, out);
    VSA_FUZZ_CHECK(static_cast<std::uint64_t>(master.frames_accepted()) + master.frames_ignored() == received);
  }
  return 0;
}
