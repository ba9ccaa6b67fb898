// SPDX-License-Identifier: Apache-2.0
// The firmware's loop against the plant, over LCM inside one process (memq://): ControlLoop,
// SimHal and Controller on this thread; PlantServer answering on the HAL's I/O thread.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "alloc_counter.h"
#include "vsa/app/app_queues.h"
#include "vsa/app/control_loop.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/control/controller.h"
#include "vsa/hal/sim_hal.h"
#include "vsa/hal/sim/plant_wire.h"
#include "vsa/plant_server/plant_server.h"
#include "vsa/plant_server/plant_state_lcm.h"
#include "vsa/sim/plant.h"
#include "vsa/sim/plant_config_file.h"
#include "vsa/sim/plant_spring_factory.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/spring_table.h"

namespace vsa {
namespace {

void Ignore(const lcm::ReceiveBuffer*, const std::string&, void*) {}

class LcmLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string configs = std::string(VSA_SOURCE_DIR) + "/config/";
    const ConfigLoad actuator = LoadActuatorConfig(configs + "default_actuator.yaml");
    ASSERT_TRUE(actuator.ok) << actuator.error;
    config_ = actuator.config;
    const sim::PlantSimConfigLoad sim =
        sim::LoadPlantSimConfig(configs + "sim_plant.yaml", config_);
    ASSERT_TRUE(sim.ok) << sim.error;
    std::string error;
    spring_truth_ = sim::MakePlantSpring(config_, sim.config.spring, &error);
    ASSERT_TRUE(spring_truth_) << error;
    plant_ = std::make_unique<sim::Plant>(config_, sim.config, *spring_truth_);

    // memq:// drops what nobody subscribes to: keep the plant's first feedback for the HAL.
    lcm_.subscribeFunction(lcm_bridge::kPlantFeedbackChannel, &Ignore, static_cast<void*>(nullptr));
    plant_server::PlantServerOptions server_options;
    server_options.clock = plant_server::Clock::kLockstep;
    server_options.rate_hz = config_.control.rate_hz;
    server_ = std::make_unique<plant_server::PlantServer>(lcm_, *plant_, server_options);
    ASSERT_TRUE(server_->Start(&error)) << error;

    SimHalOptions hal_options;
    hal_options.lockstep = true;
    hal_options.lockstep_timeout_s = 10.0;  // a bound only
    hal_options.start_timeout_s = 10.0;
    hal_ = std::make_unique<SimHal>(lcm_, hal_options);
    const char* reason = "";
    ASSERT_TRUE(hal_->Start(&reason)) << reason;

    controller_ = std::make_unique<Controller>(config_, table_);
    app::ControlLoopOptions loop_options;
    loop_options.period_s = 1.0 / config_.control.rate_hz;
    loop_options.lockstep = true;
    dut_ = std::make_unique<app::ControlLoop>(*hal_, *controller_, *queues_, loop_options);
  }

  void TearDown() override {
    if (hal_) hal_->Stop();
  }

  void Submit(std::uint32_t sequence, double equilibrium_rad, double stiffness_Nm_per_rad) {
    ActuatorCommand command;
    command.sequence = sequence;
    command.mode = static_cast<std::uint8_t>(Mode::kPosition);
    command.equilibrium_rad = equilibrium_rad;
    command.stiffness_Nm_per_rad = stiffness_Nm_per_rad;
    ASSERT_TRUE(queues_->commands.TryPush(command));
  }

  // The shipped actuator's bring-up: it homes the ball screw at start-up (homing.at_startup, the
  // plant's screw encoder incremental), then the operator zeros motor 1 and the link at rest.
  void BringUp() {
    // The plant's encoder offsets read a deflection past its limit: that fault holds homing back.
    Run(2);  // the first estimate is in: a zero before it is refused
    ActuatorCommand first;
    first.sequence = 1;
    first.mode = static_cast<std::uint8_t>(Mode::kZero);
    first.clear_faults = true;
    ASSERT_TRUE(queues_->commands.TryPush(first));
    for (int i = 0; i < 4000 && !controller_->status().homed; ++i) Run(1);
    ASSERT_TRUE(controller_->status().homed) << "not homed after 4 s of start-up homing; faults "
                                             << controller_->status().faults << ", phase "
                                             << static_cast<int>(controller_->status().homing_phase);
    ActuatorCommand zero;
    zero.sequence = 2;
    zero.mode = static_cast<std::uint8_t>(Mode::kZero);
    ASSERT_TRUE(queues_->commands.TryPush(zero));
    const std::uint32_t before = controller_->status().calibrations;
    Run(2);
    ASSERT_EQ(controller_->status().calibrations, before + 1) << "the zero was not taken";
    ASSERT_EQ(controller_->status().faults, 0u);
  }

  // Runs `cycles` cycles at the nominal period on simulated time; returns q_l of each cycle.
  std::vector<double> Run(int cycles) {
    std::vector<double> q_l;
    lcm_bridge::TelemetrySample sample;
    for (int i = 0; i < cycles; ++i) {
      dut_->RunCycle(1.0 / config_.control.rate_hz, dut_->cycles() * 1000);
      while (queues_->telemetry.TryPop(&sample)) q_l.push_back(sample.status.q_l_rad);
    }
    return q_l;
  }

  ActuatorConfig config_;
  std::unique_ptr<sim::PlantSpring> spring_truth_;
  std::unique_ptr<sim::Plant> plant_;
  lcm::LCM lcm_{"memq://"};
  std::unique_ptr<plant_server::PlantServer> server_;
  std::unique_ptr<SimHal> hal_;
  SpringTable table_{DefaultSpringTableData()};
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<app::AppQueues> queues_ = std::make_unique<app::AppQueues>();
  std::unique_ptr<app::ControlLoop> dut_;
};

TEST_F(LcmLoopTest, EquilibriumStepSettlesWithin2PercentIn500msWithAtMost10PercentOvershoot) {
  BringUp();  // idle, at rest, homed and zeroed
  Submit(3, 0.5, 200.0);
  const std::vector<double> q_l = Run(1001);
  ASSERT_EQ(q_l.size(), 1001u);
  const double peak = *std::max_element(q_l.begin(), q_l.end());
  EXPECT_LE(peak - 0.5, 0.10 * 0.5) << "overshoot";
  for (std::size_t i = 500; i < q_l.size(); ++i) {
    ASSERT_LE(std::abs(q_l[i] - 0.5), 0.02 * 0.5) << "at +" << i << " ms";
  }
  EXPECT_EQ(controller_->status().faults, 0u);
  EXPECT_EQ(dut_->stats().telemetry_dropped, 0u);
}

TEST_F(LcmLoopTest, ControlCycleDoesNotAllocate) {
  BringUp();
  Submit(3, 0.3, 300.0);
  Run(100);  // warm: every code path of a moving actuator taken once
  lcm_bridge::TelemetrySample sample;
  testing::StartCountingAllocations();
  for (int i = 0; i < 2000; ++i) {
    dut_->RunCycle(1.0 / config_.control.rate_hz, dut_->cycles() * 1000);
    while (queues_->telemetry.TryPop(&sample)) {
    }
  }
  EXPECT_EQ(testing::StopCountingAllocations(), 0) << "heap used by the control thread in the cycle";
  EXPECT_GT(std::abs(sample.status.q_l_rad), 0.29);  // it did move
  EXPECT_EQ(controller_->status().faults, 0u);
}

TEST_F(LcmLoopTest, RunHonoursTheCycleLimitInLockstep) {
  app::ControlLoopOptions options;
  options.period_s = 1.0 / config_.control.rate_hz;
  options.lockstep = true;
  options.max_cycles = 250;
  options.telemetry_decimation = 10;
  app::ControlLoop dut(*hal_, *controller_, *queues_, options);
  std::atomic<bool> stop{false};
  EXPECT_EQ(dut.Run(stop), 250u);
  EXPECT_EQ(queues_->telemetry.SizeApprox(), 25u);  // decimated by 10
  EXPECT_EQ(dut.stats().overruns, 0u);              // lockstep never misses a deadline
}

TEST_F(LcmLoopTest, PlantServerAnswersARepeatedCycleWithoutStepping) {
  const std::uint64_t steps = server_->stats().steps;
  const sim::DriveInput command{1.0, 0.0, true};
  server_->Apply(command, 1);
  server_->Apply(command, 1);  // a resend: the firmware missed the answer
  server_->Apply(command, 2);
  EXPECT_EQ(server_->stats().steps, steps + 2);
  EXPECT_EQ(server_->stats().repeats, 1u);
  EXPECT_EQ(server_->stats().last_cycle, 2);
}

void KeepFeedback(const lcm::ReceiveBuffer* buffer, const std::string&, void* last) {
  vsa_lcm::plant_feedback_t message;
  if (message.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) >= 0) {
    *static_cast<vsa_lcm::plant_feedback_t*>(last) = message;
  }
}

TEST_F(LcmLoopTest, RealTimePlantIdlesTheDrivesWhenCommandsStopAndSaysSo) {
  // One enabled command, then silence (a stalled firmware): past drives.watchdog_timeout_s of
  // plant time the drives idle and the feedback carries WATCHDOG_TIMER_EXPIRED on both motors.
  lcm::LCM lcm("memq://");
  vsa_lcm::plant_feedback_t last{};
  lcm.subscribeFunction(lcm_bridge::kPlantFeedbackChannel, &KeepFeedback, static_cast<void*>(&last));
  plant_server::PlantServerOptions options;
  options.clock = plant_server::Clock::kRealtime;
  options.rate_hz = 1000.0;
  options.duration_s = 0.15;
  options.watchdog_timeout_s = 0.03;
  plant_server::PlantServer server(lcm, *plant_, options);
  std::string error;
  ASSERT_TRUE(server.Start(&error)) << error;
  server.Apply(sim::DriveInput{5.0, 0.0, true}, 1);
  std::atomic<bool> stop{false};
  server.Run(stop);  // returns at 0.15 s of plant time
  EXPECT_EQ(server.stats().watchdog_trips, 1u);
  EXPECT_EQ(plant_->state().motor1_torque_Nm, 0.0);
  EXPECT_EQ(static_cast<std::uint32_t>(last.drive_error[0]), sim::kDriveErrorWatchdogTimerExpired);
  EXPECT_EQ(static_cast<std::uint32_t>(last.drive_error[1]), sim::kDriveErrorWatchdogTimerExpired);
  EXPECT_NE(static_cast<std::uint32_t>(last.health) & kHealthDriveFault, 0u);
}

TEST_F(LcmLoopTest, PlantStateMessageCarriesTheTrueState) {
  plant_->Step(0.01, sim::DriveInput{2.0, 0.01, true});
  const sim::PlantState& state = plant_->state();
  const vsa_lcm::plant_state_t message = plant_server::ToLcm(state, plant_->environment(), 10);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(message.getEncodedSize()));
  ASSERT_EQ(message.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  vsa_lcm::plant_state_t dut{};
  ASSERT_EQ(dut.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  EXPECT_EQ(dut.utime, 10000);  // 0.01 s of plant time
  EXPECT_EQ(dut.cycle, 10);
  EXPECT_EQ(dut.substeps, static_cast<std::int64_t>(state.substeps));
  EXPECT_EQ(dut.q_m1_rad, state.q_m1_rad);
  EXPECT_EQ(dut.dq_m1_rad_per_s, state.dq_m1_rad_per_s);
  EXPECT_EQ(dut.q_m2_rad, state.q_m2_rad);
  EXPECT_EQ(dut.q_l_rad, state.q_l_rad);
  EXPECT_EQ(dut.x_r_m, state.x_r_m);
  EXPECT_EQ(dut.delta_rad, state.delta_rad);
  EXPECT_EQ(dut.tau_spring_Nm, state.tau_spring_Nm);
  EXPECT_EQ(dut.k_Nm_per_rad, state.k_Nm_per_rad);
  EXPECT_EQ(dut.F_ax_N, state.F_ax_N);
  EXPECT_EQ(dut.tau_screw_Nm, state.tau_screw_Nm);
  EXPECT_EQ(dut.tau_env_Nm, state.tau_env_Nm);
  EXPECT_EQ(dut.motor1_torque_Nm, state.motor1_torque_Nm);
  EXPECT_EQ(dut.motor2_torque_Nm, state.motor2_torque_Nm);
  EXPECT_EQ(dut.environment_kind, plant_->environment().kind);
  EXPECT_GT(dut.q_m1_rad, 0.0);  // it moved
}

}  // namespace
}  // namespace vsa
