// SPDX-License-Identifier: Apache-2.0
#pragma once

// The firmware's side of the CAN Simple bus, as pure logic (portable: no sockets, no heap, no
// clock of its own). The SocketCAN HAL feeds it received frames with their receipt time and sends
// the frames it asks for; tests drive it against the drive emulator with a simulated clock.

#include <cstdint>

#include "vsa/can/can_bus_config.h"
#include "vsa/can/can_frame.h"
#include "vsa/can/drive_settings.h"
#include "vsa/can/odrive_codec.h"
#include "vsa/control/io.h"

namespace vsa {

/// The nodes in the order of Feedback::drive_error.
enum CanNodeIndex : int { kMotor1Node = 0, kMotor2Node = 1, kLinkNode = 2 };
constexpr int kCanNodeCount = 3;

/// What the master knows of one node, from the frames it sent.
struct CanNodeView {
  std::uint8_t node_id = 0;
  bool is_motor = false;             ///< motor nodes are put in closed loop; the link node only reports
  std::uint32_t heartbeats = 0;      ///< heartbeats received (cumulative)
  std::uint64_t heartbeat_us = 0;    ///< receipt time of the latest
  odrive::Heartbeat heartbeat;       ///< the latest
  std::uint32_t estimates = 0;       ///< encoder estimates received (cumulative)
  std::uint64_t estimate_us = 0;
  odrive::EncoderEstimates estimate;
  bool estimate_fresh = false;       ///< a new estimate arrived since the last Fill()
  std::uint32_t estimates_at_fill = 0;  ///< `estimates` at the last Fill(): more since is a skip
  std::uint32_t torques_received = 0;
  odrive::Torques torques;           ///< latest Get_Torques (zero until one arrives)
  std::uint32_t error_reports = 0;
  odrive::ErrorStatus error_status;  ///< latest Get_Error (zero until one arrives)
  std::uint32_t heartbeats_at_error_report = 0;  ///< `heartbeats` when the latest Get_Error arrived
  std::uint32_t versions = 0;        ///< Get_Version answers received
  odrive::Version version;           ///< the latest
  std::uint32_t sdo_replies = 0;     ///< TxSdo frames received
  odrive::TxSdo sdo;                 ///< the latest
};

/// Protocol logic of the bus master: bring-up, per-cycle commands, feedback and health.
///
/// States, as the interface sees them:
///  - after construction: listening; frames are recorded, nothing is sent;
///  - bring-up (BeginBringup/StepBringup): waits for heartbeats of all three nodes; with a drive
///    check plan, asks each node's Get_Version (the firmware, and the hardware the endpoint file is
///    for) and reads every setting of the plan back (RxSdo / TxSdo, one read in flight per node,
///    repeated while unanswered), after sending the motors' Set_Limits (whose velocity limit is one
///    of them): a version or a value that differs fails bring-up naming the node, the setting and
///    both values; then clears their errors, sets the motors' limits (Set_Limits, from the actuator config) and torque control with
///    passthrough input, requests closed loop and
///    verifies it from heartbeats sent after the request; bounded by master.bringup_timeout_s;
///  - running (Command/Fill): one Set_Input_Torque per motor each cycle (with the roller servo in
///    the drive, motor 2 gets a Set_Input_Pos at master.motor2_command_rate_hz instead, counted in
///    cycles so that lockstep runs are deterministic, the first one with the closed-loop request; its
///    estimates stale once one is a period late, in cycles). Motor 2's drive goes into the mode of
///    the config with each closed-loop request; while enabled, a command whose motor2_mode differs
///    from the mode the master last put the drive in switches it (Set_Controller_Mode, position
///    with the gains first), and that cycle's input goes out in the new mode: Set_Input_Torque
///    with motor2_torque_Nm as the torque, or Set_Input_Pos at once (then at its rate again);
///    homing drives motor 2 in torque with the roller servo in the drive. `enable` rising clears
///    errors, requests closed loop again and asks for heartbeats (RTR); falling requests idle.
///    A drive that is not in closed loop while enabled is reported kHealthDriveNotReady once it
///    had been confirmed, or once the request is older than bringup_timeout_s (so a re-enable
///    rides through the drives' switch). drive_error is what a node's latest heartbeat and its
///    latest Get_Error (the cyclic error message, drives.error_rate_hz: the fast path, Active_Errors
///    | Disarm_Reason) report. Error bits from before a request (which cleared errors) are
///    superseded: until the node's first heartbeat after it (the answer to its RTR, sent once the
///    drive saw Clear_Errors) drive_error shows nothing of it, and a Get_Error counts only when it
///    arrived after that heartbeat.
class OdriveMaster {
 public:
  static constexpr int kMaxFramesPerStep = 24;
  using Frames = CanFrameList<kMaxFramesPerStep>;

  enum class BringupStatus : std::uint8_t { kRunning, kDone, kFailed };

  /// `config` must pass CheckConsistency. `setup`: the limits sent to each motor (Set_Limits) with
  /// every closed-loop request, bring-up included.
  /// `plan`: what bring-up checks of the drives (vsa/can/drive_settings.h); disabled: nothing.
  explicit OdriveMaster(const CanBusConfig& config, const CanDriveSetup& setup = {}, const DriveCheckPlan& plan = {});

  /// Records one received frame (any identifier). Frames that are not a drive -> host message of
  /// one of our nodes with the DBC's length, and estimates or torques that are not finite, are
  /// ignored and counted.
  void OnFrame(const CanFrame& frame, std::uint64_t now_us);

  /// Starts bring-up at `now_us` (clears any earlier outcome).
  void BeginBringup(std::uint64_t now_us);
  /// Advances bring-up; appends the frames to send now to `out`.
  BringupStatus StepBringup(std::uint64_t now_us, Frames* out);
  /// Why bring-up failed: names the node and what was wrong (empty unless kFailed).
  const char* bringup_failure() const { return failure_; }

  /// True when every node sent an encoder estimate since the last Fill().
  bool HaveFreshEstimates() const;
  /// Feedback from the latest frames, with health bits for staleness, lost nodes, drive errors and
  /// drives not in closed loop. Marks the estimates as consumed.
  void Fill(std::uint64_t now_us, Feedback* feedback);
  /// This cycle's frames for `command` (torques, and state requests on `enable` edges).
  void Command(const MotorCommand& command, std::uint64_t now_us, Frames* out);
  /// Frames that leave the drives safe: zero torque, then idle requests.
  void StopFrames(Frames* out);
  /// Frames that disarm every motor node at once (ESTOP_REQUESTED).
  void EstopFrames(Frames* out);

  const CanNodeView& node(int index) const { return nodes_[index]; }
  /// Frames dropped as malformed or not ours (cumulative).
  std::uint32_t frames_ignored() const { return frames_ignored_; }
  /// Frames accepted (cumulative).
  std::uint32_t frames_accepted() const { return frames_accepted_; }
  /// Whether the master currently asks the motors for closed loop.
  bool closed_loop_requested() const { return closed_loop_requested_; }
  /// The control mode the master last put motor 2's drive in (the config's until a command asks
  /// for the other).
  Motor2Mode motor2_drive_mode() const { return motor2_drive_mode_; }

 private:
  enum class Phase : std::uint8_t { kIdle, kWaitHeartbeats, kCheckVersion, kCheckSettings, kWaitClosedLoop, kDone, kFailed };

  int IndexOf(std::uint8_t node_id) const;
  void RequestClosedLoop(std::uint64_t now_us, Frames* out);
  void PushTorques(double motor1_torque_Nm, double motor2_torque_Nm, Frames* out);
  void PushMotor2Position(const MotorCommand& command, Frames* out);
  void PushMotor2Mode(Motor2Mode mode, Frames* out);
  bool Motor2Fresh() const;
  void ClearDriveErrorsWhileIdle(Frames* out);
  bool Confirmed(int index) const;
  std::uint32_t ReportedError(int index) const;
  BringupStatus Fail(int index, const char* what, bool with_state, bool timed_out = true);
  void NoteMismatch(int index, const DriveSettingCheck& check, double actual);
  BringupStatus FailSettings();
  BringupStatus StepVersionCheck(std::uint64_t now_us, bool timed_out, Frames* out);
  BringupStatus StepSettingsCheck(std::uint64_t now_us, bool timed_out, Frames* out);
  void PushLimits(Frames* out);
  int NextCheck(int index, int after) const;
  void SendRead(int index, std::uint64_t now_us, Frames* out);
  void StartClosedLoop(std::uint64_t now_us, Frames* out);
  bool Expired(std::uint64_t since_us, std::uint64_t now_us, double timeout_s) const;

  CanBusConfig config_;
  CanDriveSetup setup_;
  DriveCheckPlan plan_;
  // The drive check: per node, the plan item being read (-1: none left), when it was asked, and
  // how many answers the node had sent then.
  int reading_[kCanNodeCount] = {-1, -1, -1};
  std::uint64_t read_sent_us_[kCanNodeCount] = {0, 0, 0};
  std::uint32_t sdo_at_read_[kCanNodeCount] = {0, 0, 0};
  std::uint32_t versions_at_ask_[kCanNodeCount] = {0, 0, 0};
  std::uint64_t version_asked_us_ = 0;
  int mismatches_ = 0;
  CanNodeView nodes_[kCanNodeCount];
  std::uint32_t frames_ignored_ = 0;
  std::uint32_t frames_accepted_ = 0;

  // The closed-loop request and which heartbeats came after it.
  bool closed_loop_requested_ = false;
  std::uint64_t request_us_ = 0;
  std::uint32_t heartbeats_at_request_[kCanNodeCount] = {0, 0, 0};
  std::uint32_t estimates_at_request_[kCanNodeCount] = {0, 0, 0};
  bool confirmed_[kCanNodeCount] = {false, false, false};
  // While disabled: the heartbeat count at which each node's error was last asked to clear.
  std::uint32_t cleared_at_heartbeat_[kCanNodeCount] = {0, 0, 0};

  Phase phase_ = Phase::kIdle;
  std::uint64_t bringup_start_us_ = 0;
  std::uint64_t last_feed_us_ = 0;
  std::uint64_t motor2_every_cycles_;  // position mode: motor 2 gets a Set_Input_Pos every this many cycles
  std::uint64_t motor2_countdown_ = 0;  // cycles until the next one (0: this cycle)
  Motor2Mode motor2_drive_mode_ = Motor2Mode::kTorque;  // what motor 2's drive was last told (Set_Controller_Mode)
  std::uint64_t motor2_estimate_every_cycles_;  // motor 2's estimates come every this many cycles
  std::uint64_t fills_since_motor2_estimate_ = 0;
  char failure_[320] = {};
};

/// A node's role, for messages: "motor1", "motor2", "link".
const char* CanNodeName(int index);

}  // namespace vsa
