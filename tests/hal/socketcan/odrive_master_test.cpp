// SPDX-License-Identifier: Apache-2.0
#include "vsa/can/odrive_master.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "in_process_bus.h"

// Counts heap allocations, to prove the cycle allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// GCC 12 takes the replaced operator new for a malloc mismatch once it inlines both (a false positive).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace vsa {
namespace {

using testing_can::InProcessBus;
using Status = OdriveMaster::BringupStatus;

constexpr double kTwoPi = 6.283185307179586;

MotorCommand Enabled(double tau1_Nm = 0.0, double tau2_Nm = 0.0) { return MotorCommand{tau1_Nm, tau2_Nm, true}; }

int CountSent(const InProcessBus& bus, std::uint32_t id) {
  int n = 0;
  for (const CanFrame& f : bus.sent_by_master) n += f.id == id;
  return n;
}

class OdriveMasterTest : public ::testing::Test {
 protected:
  void BringUp() { ASSERT_EQ(dut_.BringUp(), Status::kDone) << dut_.master.bringup_failure(); }
  std::uint64_t HeartbeatPeriodUs() const { return static_cast<std::uint64_t>(1e6 / config_.drives.heartbeat_rate_hz); }

  CanBusConfig config_ = testing_can::TorqueModeBus();
  InProcessBus dut_{config_};
};

TEST(OdriveMasterLimitsTest, BringUpSetsEachMotorsLimitsFromTheActuatorBeforeClosedLoop) {
  ActuatorConfig actuator;
  actuator.motor1 = {0.01, 0.05, 30.0, 20.0, 2.0, 0.5};   // torque 30 N·m, 20 rad/s, 2 N·m/A
  actuator.motor2 = {5e-6, 2e-6, 0.1, 600.0, 0.02, 1.0};  // 0.1 N·m, 600 rad/s, 0.02 N·m/A
  const CanDriveSetup setup = DriveSetupFor(actuator);
  EXPECT_FLOAT_EQ(setup.vel_limit_rev_per_s[0], static_cast<float>(20.0 / kTwoPi));
  EXPECT_FLOAT_EQ(setup.current_limit_A[0], 15.0f);
  EXPECT_FLOAT_EQ(setup.vel_limit_rev_per_s[1], static_cast<float>(600.0 / kTwoPi));
  EXPECT_FLOAT_EQ(setup.current_limit_A[1], 5.0f);
  const CanBusConfig config;
  InProcessBus bus(config, DriveTiming::kLockstep, 0.001, setup);
  ASSERT_EQ(bus.BringUp(), Status::kDone) << bus.master.bringup_failure();
  for (int i = 0; i < 2; ++i) {
    const std::uint8_t node = static_cast<std::uint8_t>(i + 1);
    const std::uint32_t limits_id = odrive::MakeId(node, odrive::Cmd::kSetLimits);
    const std::uint32_t state_id = odrive::MakeId(node, odrive::Cmd::kSetAxisState);
    int limits_at = -1, state_at = -1;
    for (int k = 0; k < static_cast<int>(bus.sent_by_master.size()); ++k) {
      if (bus.sent_by_master[k].id == limits_id && limits_at < 0) limits_at = k;
      if (bus.sent_by_master[k].id == state_id && state_at < 0) state_at = k;
    }
    ASSERT_GE(limits_at, 0) << "no Set_Limits to node " << int{node};
    EXPECT_LT(limits_at, state_at) << "limits must be set before closed loop is requested";
    // The emulator passed them to the drive model, in the shaft's units.
    EXPECT_EQ(bus.plant.limits_set[i], 1);
    EXPECT_NEAR(bus.plant.vel_limit_rad_per_s_set[i], i == 0 ? 20.0 : 600.0, 1e-4);
    EXPECT_NEAR(bus.plant.current_limit_A_set[i], i == 0 ? 15.0 : 5.0, 1e-6);
  }
  EXPECT_EQ(CountSent(bus, odrive::MakeId(3, odrive::Cmd::kSetLimits)), 0);  // the link encoder has no motor
}

TEST(OdriveMasterLimitsTest, ADriveModelsOverspeedDisarmsItsAxisAndTheMasterReportsIt) {
  const CanBusConfig config;
  InProcessBus bus(config);
  ASSERT_EQ(bus.BringUp(), Status::kDone) << bus.master.bringup_failure();
  bus.Cycle(Enabled());
  bus.plant.drive_error[1] = 0x8000u;  // VELOCITY_LIMIT_VIOLATION in motor 2's drive model
  bus.Cycle(Enabled());
  EXPECT_FALSE(bus.bank.node(kMotor2Node).closed_loop());
  EXPECT_EQ(bus.bank.node(kMotor2Node).axis_error(), 0x8000u);
  EXPECT_TRUE(bus.bank.node(kMotor1Node).closed_loop());
  Feedback fb;
  for (int i = 0; i < 200 && (fb.health & kHealthDriveFault) == 0; ++i) fb = bus.Cycle(Enabled());
  EXPECT_EQ(bus.plant.drive_error[1], 0u);  // the axis holds the error now; the model is clear for re-arming
  EXPECT_NE(fb.health & kHealthDriveFault, 0u);
  EXPECT_EQ(fb.drive_error[kMotor2Node], 0x8000u);
}

TEST(OdriveMasterPositionModeTest, TheRollerServoInTheDriveGetsItsGainsAndTargetsAtItsOwnRate) {
  ActuatorConfig actuator;
  actuator.motor1 = {0.01, 0.05, 30.0, 20.0, 2.0, 0.5};
  actuator.motor2 = {5e-6, 2e-6, 0.1, 600.0, 0.02, 1.0};
  actuator.control.roller_servo = kRollerServoInDrive;  // bandwidth 250 rad/s, damping 0.8 (defaults)
  const CanDriveSetup setup = DriveSetupFor(actuator);
  ASSERT_TRUE(setup.motor2_position_mode);
  // vel_gain 2 * 0.8 * 250 * 5e-6 = 2e-3 N·m/(rad/s) = 0.012566 N·m/(rev/s); pos_gain 250 / 1.6.
  EXPECT_NEAR(setup.motor2_vel_gain, 2e-3 * kTwoPi, 1e-7);
  EXPECT_NEAR(setup.motor2_pos_gain, 156.25, 1e-4);
  EXPECT_NEAR(setup.motor2_vel_integrator_gain, 2e-3 * 25.0 * kTwoPi, 1e-7);
  const CanBusConfig config;  // 1 kHz estimates of motor 1 and the link, motor 2 at 250 Hz
  InProcessBus bus(config, DriveTiming::kLockstep, 0.001, setup);
  ASSERT_EQ(bus.BringUp(), Status::kDone) << bus.master.bringup_failure();
  EXPECT_TRUE(bus.bank.node(kMotor2Node).position_control());
  EXPECT_TRUE(bus.bank.node(kMotor2Node).closed_loop());
  EXPECT_FALSE(bus.bank.node(kMotor1Node).position_control());
  EXPECT_EQ(CountSent(bus, odrive::MakeId(2, odrive::Cmd::kSetPosGain)), 1);
  EXPECT_EQ(CountSent(bus, odrive::MakeId(2, odrive::Cmd::kSetVelGains)), 1);
  EXPECT_EQ(bus.bank.node(kMotor2Node).pos_gain(), setup.motor2_pos_gain);
  bus.sent_by_master.clear();
  MotorCommand c = Enabled(1.0);
  c.motor2_mode = Motor2Mode::kPosition;
  c.motor2_pos_rad = 2.5;
  c.motor2_vel_ff_rad_per_s = -30.0;
  c.motor2_torque_Nm = 0.0123;  // tau_d-sized: 1230 counts at 1e5 counts per N·m
  Feedback fb;
  int stale = 0;
  for (int i = 0; i < 1000; ++i) {
    fb = bus.Cycle(c);
    stale += (fb.health & kHealthFeedbackStale) != 0;
  }
  EXPECT_EQ(stale, 0);  // motor 2's 250 Hz estimates are fresh enough
  EXPECT_EQ(fb.health, 0u);
  EXPECT_EQ(CountSent(bus, odrive::MakeId(1, odrive::Cmd::kSetInputTorque)), 1000);
  EXPECT_EQ(CountSent(bus, odrive::MakeId(2, odrive::Cmd::kSetInputTorque)), 0);
  EXPECT_NEAR(CountSent(bus, odrive::MakeId(2, odrive::Cmd::kSetInputPos)), 250, 1);
  // What the drive's position loop was told, in the shaft's units.
  EXPECT_EQ(bus.plant.last_command.motor2_mode, sim::DriveMode::kPosition);
  EXPECT_NEAR(bus.plant.last_command.motor2_pos_rad, 2.5, 1e-6);
  EXPECT_NEAR(bus.plant.last_command.motor2_vel_ff_rad_per_s, -30.0, kTwoPi * 0.005);  // 0.01 rev/s steps
  EXPECT_NEAR(bus.plant.last_command.motor2_torque_Nm, 0.0123, 5e-6);                  // 10 µN·m steps
  EXPECT_DOUBLE_EQ(bus.plant.last_command.motor1_torque_Nm, 1.0);
}

// ------------------------------------------------------------ motor 2's control mode by command

// The data frames the master sent to `node` since `from` (RTR requests left out), in order.
std::vector<CanFrame> SentTo(const InProcessBus& bus, std::uint8_t node, std::size_t from = 0) {
  std::vector<CanFrame> frames;
  for (std::size_t k = from; k < bus.sent_by_master.size(); ++k) {
    const CanFrame& f = bus.sent_by_master[k];
    if ((f.id & kCanRtrFlag) == 0 && odrive::NodeOf(f.id) == node) frames.push_back(f);
  }
  return frames;
}

// The commands of `frames`, in order, for a readable comparison.
std::vector<odrive::Cmd> CommandsOf(const std::vector<CanFrame>& frames) {
  std::vector<odrive::Cmd> cmds;
  for (const CanFrame& f : frames) cmds.push_back(static_cast<odrive::Cmd>(odrive::CmdOf(f.id)));
  return cmds;
}

odrive::SetControllerMode ModeOf(const CanFrame& frame) {
  odrive::SetControllerMode m;
  EXPECT_EQ(odrive::Decode(frame, &m), odrive::DecodeStatus::kOk);
  return m;
}

constexpr std::uint32_t kTorqueControl = static_cast<std::uint32_t>(odrive::ControlMode::kTorque);
constexpr std::uint32_t kPositionControl = static_cast<std::uint32_t>(odrive::ControlMode::kPosition);
constexpr std::uint32_t kPassthrough = static_cast<std::uint32_t>(odrive::InputMode::kPassthrough);

CanDriveSetup RollerServoInDriveSetup() {
  ActuatorConfig actuator;
  actuator.motor1 = {0.01, 0.05, 30.0, 20.0, 2.0, 0.5};
  actuator.motor2 = {5e-6, 2e-6, 0.1, 600.0, 0.02, 1.0};
  actuator.control.roller_servo = kRollerServoInDrive;
  return DriveSetupFor(actuator);
}

MotorCommand Motor2Position(double pos_rad, double tau1_Nm = 0.0) {
  MotorCommand c = Enabled(tau1_Nm);
  c.motor2_mode = Motor2Mode::kPosition;
  c.motor2_pos_rad = pos_rad;
  return c;
}

// Homing with the roller servo in the drive: motor 2 in torque control while the command asks for
// it (a host-side loop), then back in position control, each switch once, in the cycle it is asked.
TEST(OdriveMasterMotor2ModeTest, APositionServoSwitchesToTorqueWhenAskedAndBackWithoutAJump) {
  const CanDriveSetup setup = RollerServoInDriveSetup();
  ASSERT_TRUE(setup.motor2_position_mode);
  const CanBusConfig config;  // motor 2: Set_Input_Pos and estimates at 250 Hz, the cycle at 1 kHz
  InProcessBus bus(config, DriveTiming::kLockstep, 0.001, setup);
  ASSERT_EQ(bus.BringUp(), Status::kDone) << bus.master.bringup_failure();
  EXPECT_EQ(bus.master.motor2_drive_mode(), Motor2Mode::kPosition);
  Feedback fb;
  int unhealthy = 0;
  for (int i = 0; i < 10; ++i) unhealthy += bus.Cycle(Motor2Position(2.5)).health != 0;  // a target from before

  // A torque command: Set_Controller_Mode(torque) then the torque itself, in this cycle.
  std::size_t from = bus.sent_by_master.size();
  MotorCommand torque = Enabled(0.25, 0.5);
  fb = bus.Cycle(torque);
  unhealthy += fb.health != 0;
  std::vector<CanFrame> m2 = SentTo(bus, 2, from);
  ASSERT_EQ(CommandsOf(m2), (std::vector<odrive::Cmd>{odrive::Cmd::kSetControllerMode, odrive::Cmd::kSetInputTorque}));
  EXPECT_EQ(ModeOf(m2[0]).control_mode, kTorqueControl);
  EXPECT_EQ(ModeOf(m2[0]).input_mode, kPassthrough);
  odrive::SetInputTorque t;
  ASSERT_EQ(odrive::Decode(m2[1], &t), odrive::DecodeStatus::kOk);
  EXPECT_FLOAT_EQ(t.torque_Nm, 0.5f);  // the torque, not a feed-forward
  EXPECT_EQ(CommandsOf(SentTo(bus, 1, from)), (std::vector<odrive::Cmd>{odrive::Cmd::kSetInputTorque}));
  EXPECT_EQ(bus.master.motor2_drive_mode(), Motor2Mode::kTorque);
  EXPECT_TRUE(bus.bank.node(kMotor2Node).closed_loop());
  EXPECT_FALSE(bus.bank.node(kMotor2Node).position_control());
  EXPECT_DOUBLE_EQ(bus.bank.node(kMotor2Node).torque_setpoint_Nm(), 0.5);
  // The plant stepped with it in this very cycle (lockstep: motor 2 paces the steps again).
  EXPECT_EQ(bus.plant.last_command.motor2_mode, sim::DriveMode::kTorque);
  EXPECT_DOUBLE_EQ(bus.plant.last_command.motor2_torque_Nm, 0.5);

  // The next torque cycles: the torque every cycle, no further mode frame.
  from = bus.sent_by_master.size();
  fb = bus.Cycle(torque);
  unhealthy += fb.health != 0;
  EXPECT_EQ(CommandsOf(SentTo(bus, 2, from)), (std::vector<odrive::Cmd>{odrive::Cmd::kSetInputTorque}));
  torque.motor2_torque_Nm = 1.0;
  for (int i = 0; i < 98; ++i) unhealthy += bus.Cycle(torque).health != 0;
  EXPECT_EQ(CommandsOf(SentTo(bus, 2, from)), std::vector<odrive::Cmd>(99, odrive::Cmd::kSetInputTorque));
  EXPECT_EQ(CountSent(bus, odrive::MakeId(2, odrive::Cmd::kSetControllerMode)), 2);  // bring-up's, the switch
  EXPECT_DOUBLE_EQ(bus.plant.last_command.motor2_torque_Nm, 1.0);

  // Back to position (homing's back-off starts where the shaft is): the gains, the mode, the target.
  const double q2_before = bus.plant.q2;
  EXPECT_GT(std::fabs(q2_before - (-1.5)), 1e-3);  // the torque moved it
  from = bus.sent_by_master.size();
  fb = bus.Cycle(Motor2Position(q2_before + 0.01));
  unhealthy += fb.health != 0;
  m2 = SentTo(bus, 2, from);
  ASSERT_EQ(CommandsOf(m2), (std::vector<odrive::Cmd>{odrive::Cmd::kSetPosGain, odrive::Cmd::kSetVelGains,
                                                      odrive::Cmd::kSetControllerMode, odrive::Cmd::kSetInputPos}));
  odrive::SetPosGain pos_gain;
  odrive::SetVelGains vel_gains;
  odrive::SetInputPos target;
  ASSERT_EQ(odrive::Decode(m2[0], &pos_gain), odrive::DecodeStatus::kOk);
  ASSERT_EQ(odrive::Decode(m2[1], &vel_gains), odrive::DecodeStatus::kOk);
  ASSERT_EQ(odrive::Decode(m2[3], &target), odrive::DecodeStatus::kOk);
  EXPECT_FLOAT_EQ(pos_gain.pos_gain, setup.motor2_pos_gain);  // as the closed-loop request sends them
  EXPECT_FLOAT_EQ(vel_gains.vel_gain, setup.motor2_vel_gain);
  EXPECT_FLOAT_EQ(vel_gains.vel_integrator_gain, setup.motor2_vel_integrator_gain);
  EXPECT_EQ(ModeOf(m2[2]).control_mode, kPositionControl);
  EXPECT_EQ(ModeOf(m2[2]).input_mode, kPassthrough);
  EXPECT_NEAR(static_cast<double>(target.input_pos_rev) * kTwoPi, q2_before + 0.01, 1e-5);
  EXPECT_EQ(bus.master.motor2_drive_mode(), Motor2Mode::kPosition);
  EXPECT_TRUE(bus.bank.node(kMotor2Node).position_control());
  EXPECT_TRUE(bus.bank.node(kMotor2Node).closed_loop());
  // No jump: the step between the mode and the target held the shaft where it was (the drive's
  // input_pos went to its estimate), never the 2.5 rad target from before the switch.
  EXPECT_EQ(bus.plant.last_command.motor2_mode, sim::DriveMode::kPosition);
  EXPECT_DOUBLE_EQ(bus.plant.last_command.motor2_pos_rad, q2_before);
  EXPECT_NEAR(bus.bank.node(kMotor2Node).input_pos_rad(), q2_before + 0.01, 1e-5);
  // Then at its own rate again: the next Set_Input_Pos one motor-2 period (4 cycles) later.
  from = bus.sent_by_master.size();
  for (int i = 0; i < 4; ++i) unhealthy += bus.Cycle(Motor2Position(q2_before + 0.01)).health != 0;
  EXPECT_EQ(CommandsOf(SentTo(bus, 2, from)), (std::vector<odrive::Cmd>{odrive::Cmd::kSetInputPos}));
  EXPECT_NEAR(bus.plant.last_command.motor2_pos_rad, q2_before + 0.01, 1e-5);
  EXPECT_EQ(CountSent(bus, odrive::MakeId(2, odrive::Cmd::kSetControllerMode)), 3);
  EXPECT_EQ(unhealthy, 0);  // no stale feedback, no drive not ready, through both switches
}

// A fresh closed-loop request puts motor 2 in the config's mode, and a torque command switches it
// again in that same cycle; while disabled nothing switches.
TEST(OdriveMasterMotor2ModeTest, AClosedLoopRequestStartsFromTheConfigsMode) {
  const CanDriveSetup setup = RollerServoInDriveSetup();
  InProcessBus bus(CanBusConfig{}, DriveTiming::kLockstep, 0.001, setup);
  ASSERT_EQ(bus.BringUp(), Status::kDone) << bus.master.bringup_failure();
  bus.Cycle(Enabled(0.0, 0.2));
  ASSERT_EQ(bus.master.motor2_drive_mode(), Motor2Mode::kTorque);
  std::size_t from = bus.sent_by_master.size();
  for (int i = 0; i < 3; ++i) bus.Cycle(MotorCommand{});  // disabled: zero torque, idle, no mode frames
  EXPECT_EQ(CommandsOf(SentTo(bus, 2, from)),
            (std::vector<odrive::Cmd>{odrive::Cmd::kSetAxisState, odrive::Cmd::kSetInputTorque, odrive::Cmd::kSetInputTorque,
                                      odrive::Cmd::kSetInputTorque}));
  EXPECT_FALSE(bus.bank.node(kMotor2Node).closed_loop());

  // Enabled with a torque command: the request's position mode, then the switch to torque.
  from = bus.sent_by_master.size();
  bus.Cycle(Enabled(0.0, 0.3));
  std::vector<CanFrame> m2 = SentTo(bus, 2, from);
  std::vector<CanFrame> modes;
  for (const CanFrame& f : m2) {
    if (odrive::CmdOf(f.id) == static_cast<std::uint8_t>(odrive::Cmd::kSetControllerMode)) modes.push_back(f);
  }
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_EQ(ModeOf(modes[0]).control_mode, kPositionControl);
  EXPECT_EQ(ModeOf(modes[1]).control_mode, kTorqueControl);
  EXPECT_EQ(CommandsOf(m2).back(), odrive::Cmd::kSetInputTorque);
  EXPECT_EQ(CountSent(bus, odrive::MakeId(2, odrive::Cmd::kSetInputPos)), 0);
  Feedback fb;
  for (int i = 0; i < 150 && (i == 0 || fb.health != 0); ++i) fb = bus.Cycle(Enabled(0.0, 0.3));
  EXPECT_EQ(fb.health, 0u);
  EXPECT_TRUE(bus.bank.node(kMotor2Node).closed_loop());
  EXPECT_FALSE(bus.bank.node(kMotor2Node).position_control());
  EXPECT_DOUBLE_EQ(bus.bank.node(kMotor2Node).torque_setpoint_Nm(), static_cast<double>(0.3f));

  // Disabled and enabled with a position command: the request's mode is the one asked, no switch.
  bus.Cycle(MotorCommand{});
  from = bus.sent_by_master.size();
  bus.Cycle(Motor2Position(bus.plant.q2));
  m2 = SentTo(bus, 2, from);
  int mode_frames = 0;
  for (const CanFrame& f : m2) mode_frames += odrive::CmdOf(f.id) == static_cast<std::uint8_t>(odrive::Cmd::kSetControllerMode);
  EXPECT_EQ(mode_frames, 1);
  EXPECT_EQ(CommandsOf(m2).back(), odrive::Cmd::kSetInputPos);
  EXPECT_EQ(bus.master.motor2_drive_mode(), Motor2Mode::kPosition);
}

// The roller servo in the host (torque control from the config): a position command switches the
// drive the same way, with the setup's gains, and a torque command switches it back.
TEST_F(OdriveMasterTest, AHostRollerServoSwitchesToPositionControlWhenAskedAndBack) {
  BringUp();
  ASSERT_EQ(dut_.master.motor2_drive_mode(), Motor2Mode::kTorque);
  dut_.Cycle(Enabled(0.0, 0.1));
  std::size_t from = dut_.sent_by_master.size();
  dut_.Cycle(Motor2Position(dut_.plant.q2));
  std::vector<CanFrame> m2 = SentTo(dut_, 2, from);
  ASSERT_EQ(CommandsOf(m2), (std::vector<odrive::Cmd>{odrive::Cmd::kSetPosGain, odrive::Cmd::kSetVelGains,
                                                      odrive::Cmd::kSetControllerMode, odrive::Cmd::kSetInputPos}));
  EXPECT_EQ(ModeOf(m2[2]).control_mode, kPositionControl);
  EXPECT_TRUE(dut_.bank.node(kMotor2Node).position_control());
  from = dut_.sent_by_master.size();
  dut_.Cycle(Enabled(0.0, 0.2));
  m2 = SentTo(dut_, 2, from);
  ASSERT_EQ(CommandsOf(m2), (std::vector<odrive::Cmd>{odrive::Cmd::kSetControllerMode, odrive::Cmd::kSetInputTorque}));
  EXPECT_EQ(ModeOf(m2[0]).control_mode, kTorqueControl);
  EXPECT_FALSE(dut_.bank.node(kMotor2Node).position_control());
  Feedback fb;
  for (int i = 0; i < 10; ++i) fb = dut_.Cycle(Enabled(0.0, 0.2));
  EXPECT_EQ(fb.health, 0u);
}

TEST_F(OdriveMasterTest, BringUpClearsErrorsSetsTorqueModeAndVerifiesClosedLoop) {
  BringUp();
  EXPECT_TRUE(dut_.bank.node(kMotor1Node).closed_loop());
  EXPECT_TRUE(dut_.bank.node(kMotor2Node).closed_loop());
  EXPECT_FALSE(dut_.bank.node(kLinkNode).closed_loop());  // the link encoder is never armed
  for (std::uint8_t node : {std::uint8_t{1}, std::uint8_t{2}, std::uint8_t{3}}) {
    EXPECT_EQ(CountSent(dut_, odrive::MakeId(node, odrive::Cmd::kClearErrors)), 1);
  }
  for (std::uint8_t node : {std::uint8_t{1}, std::uint8_t{2}}) {
    EXPECT_EQ(CountSent(dut_, odrive::MakeId(node, odrive::Cmd::kSetControllerMode)), 1);
    EXPECT_EQ(CountSent(dut_, odrive::MakeId(node, odrive::Cmd::kSetAxisState)), 1);
  }
  EXPECT_EQ(CountSent(dut_, odrive::MakeId(3, odrive::Cmd::kSetAxisState)), 0);
  EXPECT_STREQ(dut_.master.bringup_failure(), "");
}

TEST_F(OdriveMasterTest, BringUpWaitsForHeartbeatsBeforeSendingAnything) {
  dut_.master.BeginBringup(dut_.now_us);
  OdriveMaster::Frames frames;
  EXPECT_EQ(dut_.master.StepBringup(dut_.now_us, &frames), Status::kRunning);
  EXPECT_EQ(frames.count, 0);
}

TEST_F(OdriveMasterTest, BringUpNamesTheNodeThatSendsNoHeartbeat) {
  dut_.bank.SetSilent(kLinkNode, true);
  EXPECT_EQ(dut_.BringUp(), Status::kFailed);
  const std::string failure = dut_.master.bringup_failure();
  EXPECT_NE(failure.find("node 3 (link)"), std::string::npos) << failure;
  EXPECT_NE(failure.find("no heartbeat"), std::string::npos) << failure;
  EXPECT_NE(failure.find("[bring-up timeout "), std::string::npos) << failure;  // silence: the timeout ended it
}

TEST_F(OdriveMasterTest, BringUpFailsEarlyWhenADriveKeepsAnError) {
  dut_.bank.SetPersistentError(kMotor2Node, odrive::kErrorDcBusUnderVoltage);  // survives Clear_Errors
  const std::uint64_t start_us = dut_.now_us;
  EXPECT_EQ(dut_.BringUp(), Status::kFailed);
  const std::string failure = dut_.master.bringup_failure();
  EXPECT_NE(failure.find("node 2 (motor2)"), std::string::npos) << failure;
  EXPECT_NE(failure.find("refused closed loop"), std::string::npos) << failure;
  EXPECT_EQ(failure.find("bring-up timeout"), std::string::npos) << failure;  // refused, not timed out
  EXPECT_NE(failure.find("DC_BUS_UNDER_VOLTAGE"), std::string::npos) << failure;
  EXPECT_NE(failure.find("state IDLE"), std::string::npos) << failure;
  // Early: two heartbeats after the request, not the whole bring-up timeout.
  EXPECT_LT(static_cast<double>(dut_.now_us - start_us) * 1e-6, config_.master.bringup_timeout_s / 2);
}

TEST_F(OdriveMasterTest, BringUpTimesOutNamingADriveThatNeverSwitches) {
  dut_.bank.SetSilent(kMotor1Node, true);
  dut_.master.BeginBringup(dut_.now_us);
  // Heartbeats of all three first (motor 1 heard, then unplugged before the requests).
  dut_.bank.SetSilent(kMotor1Node, false);
  dut_.Pass(1000);
  OdriveMaster::Frames frames;
  ASSERT_EQ(dut_.master.StepBringup(dut_.now_us, &frames), Status::kRunning);
  dut_.bank.SetSilent(kMotor1Node, true);
  dut_.ToDrives(frames);
  Status status = Status::kRunning;
  for (int i = 0; i < 100000 && status == Status::kRunning; ++i) {
    dut_.Pass(1000);
    frames.Clear();
    status = dut_.master.StepBringup(dut_.now_us, &frames);
    dut_.ToDrives(frames);
  }
  ASSERT_EQ(status, Status::kFailed);
  const std::string failure = dut_.master.bringup_failure();
  EXPECT_NE(failure.find("node 1 (motor1): no heartbeat since the closed-loop request"), std::string::npos) << failure;
}

TEST_F(OdriveMasterTest, ACycleReportsEstimatesInRadiansAndAppliesTheTorques) {
  BringUp();
  const int steps_before = dut_.plant.steps;
  const Feedback fb = dut_.Cycle(Enabled(2.0, -0.05));
  EXPECT_EQ(dut_.plant.steps, steps_before + 1);  // lockstep: one step per pair of torques
  EXPECT_DOUBLE_EQ(dut_.plant.last_command.motor1_torque_Nm, 2.0);
  EXPECT_NEAR(dut_.plant.last_command.motor2_torque_Nm, -0.05, 1e-7);  // float on the wire
  EXPECT_EQ(fb.health, 0u);
  // The wire carries float turns: compare at float precision.
  EXPECT_NEAR(fb.motor1.position_rad, dut_.plant.q1, 1e-6 * kTwoPi);
  EXPECT_NEAR(fb.motor2.position_rad, dut_.plant.q2, 1e-6 * kTwoPi);
  EXPECT_NEAR(fb.link.position_rad, dut_.plant.q1 + dut_.plant.link_offset_rad, 1e-6 * kTwoPi);
  EXPECT_NEAR(fb.motor1.velocity_rad_per_s, dut_.plant.v1, 1e-6);
  for (std::uint32_t e : fb.drive_error) EXPECT_EQ(e, 0u);
}

TEST_F(OdriveMasterTest, DrivesThatStopAnsweringAreStaleAtOnceAndLostAfterTheTimeout) {
  BringUp();
  EXPECT_EQ(dut_.Cycle(Enabled()).health, 0u);
  dut_.bank.SetSilent(-1, true);
  const Feedback first = dut_.Cycle(Enabled());
  EXPECT_TRUE(first.health & kHealthFeedbackStale);
  EXPECT_FALSE(first.health & kHealthFeedbackLost);
  Feedback fb;
  const int cycles = static_cast<int>(config_.master.heartbeat_timeout_s * 1000) + 2;
  for (int i = 0; i < cycles; ++i) fb = dut_.Cycle(Enabled());
  EXPECT_TRUE(fb.health & kHealthFeedbackLost);
  EXPECT_TRUE(fb.health & kHealthFeedbackStale);
}

// Real-time drives send an estimate every control period: a cycle that comes late finds two or
// more, and the one it uses is not the next after the last (readings_skipped: the encoder
// innovation is not judged across it), with no health bit (the drives are sound); the next cycle
// on time is clean again.
TEST(OdriveMasterReadingsTest, ALateCycleThatFindsTwoEstimatesSaysItSkippedOne) {
  InProcessBus bus(testing_can::TorqueModeBus(), DriveTiming::kRealTime, 0.001);
  ASSERT_EQ(bus.BringUp(), Status::kDone) << bus.master.bringup_failure();
  Feedback fb;
  for (int i = 0; i < 5; ++i) fb = bus.Cycle(Enabled());
  EXPECT_FALSE(fb.readings_skipped);
  OdriveMaster::Frames frames;
  bus.master.Command(Enabled(), bus.now_us, &frames);
  bus.ToDrives(frames);
  bus.Pass(1000);
  bus.Pass(1000);  // the master was late by a period: two estimates of each drive wait
  bus.master.Fill(bus.now_us, &fb);
  EXPECT_TRUE(fb.readings_skipped);
  EXPECT_EQ(fb.health, 0u);  // what it has is fresh
  fb = bus.Cycle(Enabled());
  EXPECT_FALSE(fb.readings_skipped);
}

TEST_F(OdriveMasterTest, AnAxisErrorIsReportedWithTheDrivesOwnBits) {
  BringUp();
  dut_.bank.InjectError(kMotor2Node, odrive::kErrorCurrentLimitViolation);
  Feedback fb;
  // Cycling (the watchdog fed) until the next heartbeat, which carries it.
  for (std::uint64_t t = 0; t <= HeartbeatPeriodUs(); t += 1000) fb = dut_.Cycle(Enabled());
  EXPECT_EQ(fb.drive_error[kMotor2Node], odrive::kErrorCurrentLimitViolation);
  EXPECT_EQ(fb.drive_error[kMotor1Node], 0u);
  EXPECT_TRUE(fb.health & kHealthDriveFault);
  EXPECT_TRUE(fb.health & kHealthDriveNotReady);  // it disarmed
}

TEST_F(OdriveMasterTest, AnAxisErrorArrivesWithTheNextErrorStatusWellBeforeTheNextHeartbeat) {
  ASSERT_GT(config_.drives.error_rate_hz, config_.drives.heartbeat_rate_hz);
  BringUp();
  for (int i = 0; i < 7; ++i) dut_.Cycle(Enabled());  // off the error message's phase
  dut_.bank.InjectError(kMotor2Node, odrive::kErrorCurrentLimitViolation);
  const int error_period_cycles = static_cast<int>(1000.0 / config_.drives.error_rate_hz);
  int cycles = 0;
  Feedback fb;
  while (cycles < 1000 && fb.drive_error[kMotor2Node] == 0) {
    fb = dut_.Cycle(Enabled());
    ++cycles;
  }
  EXPECT_EQ(fb.drive_error[kMotor2Node], odrive::kErrorCurrentLimitViolation);
  EXPECT_TRUE(fb.health & kHealthDriveFault);
  EXPECT_LE(cycles, error_period_cycles);  // within one error period (20 ms), not a heartbeat's 100 ms
  EXPECT_GE(dut_.master.node(kMotor2Node).error_reports, 1u);
}

TEST_F(OdriveMasterTest, AnErrorStatusFromBeforeAReEnableIsSupersededByTheDrivesAnswer) {
  BringUp();
  dut_.bank.InjectError(kMotor2Node, odrive::kErrorCurrentLimitViolation);
  Feedback fb;
  for (int i = 0; i < 100 && fb.drive_error[kMotor2Node] == 0; ++i) fb = dut_.Cycle(Enabled());
  ASSERT_EQ(fb.drive_error[kMotor2Node], odrive::kErrorCurrentLimitViolation);
  for (int i = 0; i < 3; ++i) dut_.Cycle(MotorCommand{});  // disabled: the master clears it at the drive
  // Re-enabled: the Get_Error that reported the fault is older than the request; nothing of it shows.
  for (int i = 0; i < 300; ++i) {
    fb = dut_.Cycle(Enabled());
    ASSERT_EQ(fb.drive_error[kMotor2Node], 0u) << "cycle " << i;
  }
  EXPECT_EQ(fb.health, 0u);
}

TEST_F(OdriveMasterTest, WhileDisabledAPassingDriveErrorIsClearedAtTheDriveOncePerHeartbeat) {
  BringUp();
  dut_.bank.InjectError(kMotor2Node, odrive::kErrorCurrentLimitViolation);
  Feedback fb;
  for (std::uint64_t t = 0; t <= HeartbeatPeriodUs(); t += 1000) fb = dut_.Cycle(Enabled());
  ASSERT_EQ(fb.drive_error[kMotor2Node], odrive::kErrorCurrentLimitViolation);
  // The controller latches the fault and disables; the master asks the drive to clear, once.
  const int before = CountSent(dut_, odrive::MakeId(2, odrive::Cmd::kClearErrors));
  for (int i = 0; i < 5; ++i) fb = dut_.Cycle(MotorCommand{});
  EXPECT_EQ(CountSent(dut_, odrive::MakeId(2, odrive::Cmd::kClearErrors)), before + 1);
  EXPECT_EQ(CountSent(dut_, odrive::MakeId(1, odrive::Cmd::kClearErrors)), 1);  // bring-up only
  EXPECT_EQ(dut_.bank.node(kMotor2Node).axis_error(), 0u);
  for (std::uint64_t t = 0; t <= HeartbeatPeriodUs(); t += 1000) fb = dut_.Cycle(MotorCommand{});
  EXPECT_EQ(fb.drive_error[kMotor2Node], 0u);  // its next heartbeat says so: clear_faults can succeed
  EXPECT_EQ(CountSent(dut_, odrive::MakeId(2, odrive::Cmd::kClearErrors)), before + 1);
}

TEST_F(OdriveMasterTest, WhileDisabledTheGetErrorFromBeforeTheClearNoLongerCounts) {
  // Heartbeats off the path: only the cyclic Get_Error reports the error.
  BringUp();
  dut_.bank.InjectError(kMotor2Node, odrive::kErrorCurrentLimitViolation);
  Feedback fb;
  for (int i = 0; i < 100 && fb.drive_error[kMotor2Node] == 0; ++i) fb = dut_.Cycle(Enabled());
  ASSERT_EQ(fb.drive_error[kMotor2Node], odrive::kErrorCurrentLimitViolation);
  const std::uint32_t error_reports = dut_.master.node(kMotor2Node).error_reports;
  fb = dut_.Cycle(MotorCommand{});  // disabled: Clear_Errors goes out this cycle
  // The latest Get_Error still carries the bits, but it came before the clear: superseded at once,
  // not one error_msg_rate_ms later when the next Get_Error arrives.
  fb = dut_.Cycle(MotorCommand{});
  if (dut_.master.node(kMotor2Node).error_reports == error_reports) {
    EXPECT_NE(dut_.master.node(kMotor2Node).error_status.active_errors, 0u);
  }
  EXPECT_EQ(fb.drive_error[kMotor2Node] & dut_.master.node(kMotor2Node).error_status.active_errors &
                ~dut_.master.node(kMotor2Node).heartbeat.axis_error,
            0u);
}

TEST_F(OdriveMasterTest, TheDrivesWatchdogTripsWhenTheMasterFallsSilent) {
  BringUp();
  dut_.Cycle(Enabled());
  const auto watchdog_us = static_cast<std::uint64_t>(config_.drives.watchdog_timeout_s * 1e6);
  dut_.Pass(watchdog_us + 1000);
  dut_.Pass(HeartbeatPeriodUs());
  EXPECT_FALSE(dut_.bank.node(kMotor1Node).closed_loop());
  Feedback fb;
  dut_.master.Fill(dut_.now_us, &fb);
  EXPECT_EQ(fb.drive_error[kMotor1Node], odrive::kErrorWatchdogTimerExpired);
  EXPECT_EQ(fb.drive_error[kMotor2Node], odrive::kErrorWatchdogTimerExpired);
  EXPECT_TRUE(fb.health & kHealthDriveNotReady);
  EXPECT_TRUE(fb.health & kHealthDriveFault);
}

TEST_F(OdriveMasterTest, ReEnablingClearsErrorsAndRidesThroughTheSwitch) {
  BringUp();
  dut_.Pass(static_cast<std::uint64_t>(config_.drives.watchdog_timeout_s * 1e6) + HeartbeatPeriodUs() + 1000);
  dut_.Cycle(MotorCommand{});  // disable: idle requested, nothing not-ready about idle drives
  EXPECT_FALSE(dut_.master.closed_loop_requested());
  const std::size_t before = dut_.sent_by_master.size();
  Feedback fb = dut_.Cycle(Enabled());
  // Bring-up, the idle master clearing the watchdog error, the re-enable.
  EXPECT_EQ(CountSent(dut_, odrive::MakeId(1, odrive::Cmd::kClearErrors)), 3);
  EXPECT_GT(dut_.sent_by_master.size(), before + 2);
  EXPECT_FALSE(fb.health & kHealthDriveNotReady);  // switching, not failing
  for (int i = 0; i < 150 && (fb.health != 0); ++i) fb = dut_.Cycle(Enabled());
  EXPECT_EQ(fb.health, 0u);
  EXPECT_TRUE(dut_.bank.node(kMotor1Node).closed_loop());
  EXPECT_EQ(fb.drive_error[kMotor1Node], 0u);
}

TEST_F(OdriveMasterTest, DisablingIdlesTheMotorsWithoutNotReady) {
  BringUp();
  Feedback fb = dut_.Cycle(MotorCommand{1.0, 0.01, false});
  EXPECT_FALSE(dut_.bank.node(kMotor1Node).closed_loop());
  EXPECT_FALSE(dut_.bank.node(kMotor2Node).closed_loop());
  EXPECT_DOUBLE_EQ(dut_.plant.last_command.motor1_torque_Nm, 0.0);
  dut_.Pass(HeartbeatPeriodUs());
  for (int i = 0; i < 10; ++i) fb = dut_.Cycle(MotorCommand{});
  EXPECT_EQ(fb.health, 0u);
}

TEST_F(OdriveMasterTest, NonFiniteTorquesGoOutAsZero) {
  BringUp();
  dut_.Cycle(Enabled(std::nan(""), INFINITY));
  EXPECT_EQ(dut_.plant.last_command.motor1_torque_Nm, 0.0);
  EXPECT_EQ(dut_.plant.last_command.motor2_torque_Nm, 0.0);
}

TEST_F(OdriveMasterTest, GarbageChangesNothingAndIsCounted) {
  BringUp();
  const Feedback before = dut_.Cycle(Enabled());
  const std::uint32_t ignored_before = dut_.master.frames_ignored();
  CanFrame short_estimate = odrive::Encode(1, odrive::EncoderEstimates{100.0f, 100.0f});
  short_estimate.len = 4;
  CanFrame long_heartbeat = odrive::Encode(2, odrive::Heartbeat{0xFFFFFFFFu, 1, 0, false});
  long_heartbeat.len = 7;
  CanFrame unknown_cmd = odrive::Encode(3, odrive::EncoderEstimates{100.0f, 0.0f});
  unknown_cmd.id = odrive::MakeId(3, static_cast<odrive::Cmd>(0x1E));
  CanFrame extended = odrive::Encode(1, odrive::EncoderEstimates{100.0f, 0.0f});
  extended.id |= kCanEffFlag;
  const CanFrame other_node = odrive::Encode(9, odrive::EncoderEstimates{100.0f, 0.0f});
  const CanFrame rtr = odrive::EncodeRequest(1, odrive::Cmd::kGetEncoderEstimates);
  const CanFrame host_to_drive = odrive::Encode(1, odrive::SetInputTorque{5.0f});
  const CanFrame garbage[] = {short_estimate, long_heartbeat, unknown_cmd, extended, other_node, rtr, host_to_drive};
  for (const CanFrame& f : garbage) dut_.master.OnFrame(f, dut_.now_us);
  EXPECT_EQ(dut_.master.frames_ignored(), ignored_before + 7);
  const Feedback after = dut_.Cycle(Enabled());
  EXPECT_EQ(after.health, 0u);
  EXPECT_EQ(after.frames_ignored, ignored_before + 7);
  EXPECT_NEAR(after.motor1.position_rad, before.motor1.position_rad, 1e-3);
  for (std::uint32_t e : after.drive_error) EXPECT_EQ(e, 0u);
}

// A second actuator on the same bus (nodes 4, 5, 6: config/can_bus_second_actuator.yaml):
// its master's commands and its drives' answers reach this master only if the socket's filter lets
// them through; then each is ignored and counted, and nothing of this actuator changes.
TEST_F(OdriveMasterTest, ASecondActuatorsTrafficIsIgnoredAndCounted) {
  BringUp();
  const Feedback before = dut_.Cycle(Enabled());
  const std::uint32_t ignored_before = dut_.master.frames_ignored();
  int sent = 0;
  for (std::uint8_t node = 4; node <= 6; ++node) {
    const CanFrame traffic[] = {odrive::Encode(node, odrive::EncoderEstimates{50.0f, 3.0f}),
                                odrive::Encode(node, odrive::Heartbeat{0x800u, 1, 0, false}),
                                odrive::Encode(node, odrive::Torques{1.0f, 2.0f}),
                                odrive::Encode(node, odrive::SetInputTorque{4.0f}),
                                odrive::EncodeRequest(node, odrive::Cmd::kGetEncoderEstimates)};
    for (const CanFrame& f : traffic) {
      dut_.master.OnFrame(f, dut_.now_us);
      ++sent;
    }
  }
  EXPECT_EQ(dut_.master.frames_ignored(), ignored_before + static_cast<std::uint32_t>(sent));
  const Feedback after = dut_.Cycle(Enabled());
  EXPECT_EQ(after.health, 0u);
  EXPECT_NEAR(after.motor1.position_rad, before.motor1.position_rad, 1e-3);
  EXPECT_NEAR(after.link.position_rad, before.link.position_rad, 1e-3);
  for (std::uint32_t e : after.drive_error) EXPECT_EQ(e, 0u);
}

// Found by tests/fuzz/can_master_fuzz: a NaN estimate went into the Feedback as NaN. Now it is
// malformed: ignored and counted, the last finite value stays and the feedback goes stale.
TEST_F(OdriveMasterTest, NonFiniteEstimatesAndTorquesAreIgnoredNotPassedOn) {
  BringUp();
  const Feedback before = dut_.Cycle(Enabled());
  const std::uint32_t ignored_before = dut_.master.frames_ignored();
  const CanFrame bad[] = {odrive::Encode(1, odrive::EncoderEstimates{std::nanf(""), 0.0f}),
                          odrive::Encode(2, odrive::EncoderEstimates{0.0f, INFINITY}),
                          odrive::Encode(3, odrive::EncoderEstimates{-INFINITY, std::nanf("")}),
                          odrive::Encode(1, odrive::Torques{0.0f, std::nanf("")})};
  for (const CanFrame& f : bad) dut_.master.OnFrame(f, dut_.now_us);
  EXPECT_EQ(dut_.master.frames_ignored(), ignored_before + 4);
  Feedback fb;
  dut_.master.Fill(dut_.now_us, &fb);
  EXPECT_NE(fb.health & kHealthFeedbackStale, 0u);  // nothing fresh came
  for (const AxisFeedback* a : {&fb.motor1, &fb.motor2, &fb.link}) {
    EXPECT_TRUE(std::isfinite(a->position_rad) && std::isfinite(a->velocity_rad_per_s));
  }
  EXPECT_TRUE(std::isfinite(fb.motor1_torque_Nm));
  EXPECT_DOUBLE_EQ(fb.motor1.position_rad, before.motor1.position_rad);
}

TEST_F(OdriveMasterTest, StopAndEstopLeaveTheMotorsIdle) {
  BringUp();
  OdriveMaster::Frames frames;
  dut_.master.StopFrames(&frames);
  dut_.ToDrives(frames);
  EXPECT_FALSE(dut_.bank.node(kMotor1Node).closed_loop());
  EXPECT_EQ(dut_.bank.node(kMotor1Node).axis_error(), 0u);

  ASSERT_EQ(dut_.BringUp(), Status::kDone);
  frames.Clear();
  dut_.master.EstopFrames(&frames);
  dut_.ToDrives(frames);
  EXPECT_FALSE(dut_.bank.node(kMotor2Node).closed_loop());
  EXPECT_EQ(dut_.bank.node(kMotor2Node).axis_error(), odrive::kErrorEstopRequested);
}

TEST_F(OdriveMasterTest, TheCycleDoesNotAllocate) {
  BringUp();
  dut_.record = false;
  dut_.Cycle(Enabled());
  const long before = g_allocations.load();
  for (int i = 0; i < 5000; ++i) dut_.Cycle(Enabled(0.1 * std::sin(i * 0.01), 0.001));
  EXPECT_EQ(g_allocations.load(), before);
}

TEST(CanNodeNameTest, NamesTheRoles) {
  EXPECT_STREQ(CanNodeName(kMotor1Node), "motor1");
  EXPECT_STREQ(CanNodeName(kMotor2Node), "motor2");
  EXPECT_STREQ(CanNodeName(kLinkNode), "link");
}

}  // namespace
}  // namespace vsa
