// SPDX-License-Identifier: Apache-2.0
#pragma once

// The real controller against the real plant in one process, in lockstep, no LCM:
//   feedback = plant.Sense(); command = dut.Update(feedback, dt); plant.Step(dt, command),
// through vsa/sim/hal_link.h (the front ends' translation, without a bus).
// The product's actuator (config/default_actuator.yaml), the firmware's generated spring
// table as the estimate, the elastica as the plant's truth, the encoders quantised and seeded noise
// on: the same numbers every run.

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>

#include "vsa/sim/hal_link.h"
#include "noisy_sim_config.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/control/controller.h"
#include "vsa/sim/plant.h"
#include "vsa/sim/plant_spring_factory.h"
#include "vsa/sim/small_deflection_spring.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/spring_table.h"

namespace vsa::testing {


/// The product's actuator with its screw taken as homed: the shipped config homes at start-up
/// (homing.required, at_startup), and a rig starts where a homed actuator is (the plant's absolute
/// screw encoder, NoisySimConfig); the stiffness check armed on the nominal table. Homing itself: homing_test.cpp, with the flags back on.
inline ActuatorConfig DefaultActuator() {
  const ConfigLoad load = LoadActuatorConfig(std::string(VSA_SOURCE_DIR) + "/config/default_actuator.yaml");
  EXPECT_TRUE(load.ok) << load.error;
  ActuatorConfig config = load.config;
  config.homing.required = 0;
  config.homing.at_startup = 0;
  // The rig's plant runs the nominal spring, the table's own: the stiffness check trusts it (as the
  // sessions on the simulated plant do; docs/design.md, Plausibility).
  config.control.stiffness_check_nominal_table = 1;
  return config;
}

class ClosedLoopRig {
 public:
  static constexpr double kDt_s = 0.001;

  /// `table`: the controller's spring table (default the compiled-in one); it must outlive the rig.
  explicit ClosedLoopRig(const ActuatorConfig& actuator = DefaultActuator(),
                         const sim::PlantSimConfig& sim = NoisySimConfig(),
                         const SpringTableData& table = DefaultSpringTableData())
      : actuator_(actuator), sim_(sim), truth_(MakeTruth()), plant_(actuator_, sim_, *truth_),
        table_(table), dut_(actuator_, table_) {
    feedback_ = sim::ToFeedback(plant_.Sense());
  }

  /// One lockstep cycle; returns what the controller commanded.
  MotorCommand Cycle() {
    last_ = dut_.Update(feedback_, kDt_s);
    plant_.Step(kDt_s, sim::ToDriveInput(last_));
    feedback_ = sim::ToFeedback(plant_.Sense());
    return last_;
  }
  /// Runs for `seconds`, re-sending the last command every 0.1 s (the operator's heartbeat) unless
  /// keep_alive_ is off.
  void Run(double seconds) {
    for (int i = 0, n = Cycles(seconds); i < n; ++i) Tick();
  }
  /// One cycle, with the heartbeat.
  MotorCommand Tick() {
    if (keep_alive_ && ++since_sent_ >= Cycles(0.1)) Send(last_command_);
    return Cycle();
  }
  static int Cycles(double seconds) { return static_cast<int>(seconds / kDt_s + 0.5); }

  CommandReason Send(ActuatorCommand command) {
    last_command_ = command;
    since_sent_ = 0;
    command.sequence = ++sequence_;
    return dut_.Submit(command, static_cast<std::uint64_t>(plant_.state().time_s * 1e6));
  }
  CommandReason Position(double equilibrium_rad, double k_Nm_per_rad) {
    ActuatorCommand c;
    c.mode = static_cast<std::uint8_t>(Mode::kPosition);
    c.equilibrium_rad = equilibrium_rad;
    c.stiffness_Nm_per_rad = k_Nm_per_rad;
    return Send(c);
  }
  /// Enables at rest in position mode with stiffness k and waits for the roller to get there.
  void EnableAt(double k_Nm_per_rad, double equilibrium_rad = 0.0) {
    Cycle();
    const CommandReason why = Position(equilibrium_rad, k_Nm_per_rad);
    EXPECT_TRUE(why == CommandReason::kAccepted || why == CommandReason::kStiffnessOutOfRange)
        << CommandReasonName(why);
    Run(0.4);
  }
  void SetEnvironment(const sim::EnvironmentConfig& environment) {
    const ConfigError error = plant_.SetEnvironment(environment);
    EXPECT_TRUE(error.ok()) << error.field << ": " << error.message;
  }

  /// A constant external torque on the link from now on, reached by a 0.1 s ramp.
  void Push(double torque_Nm) {
    sim::EnvironmentConfig e;
    e.kind = static_cast<int>(sim::EnvironmentKind::kTorqueProfile);
    e.torque_profile.point_count = 2;
    e.torque_profile.points[0] = {truth().time_s, truth().tau_env_Nm};
    e.torque_profile.points[1] = {truth().time_s + 0.1, torque_Nm};
    SetEnvironment(e);
  }
  /// A stiff wall at angle_rad blocking the link above it.
  void Wall(double angle_rad) {
    sim::EnvironmentConfig e;
    e.kind = static_cast<int>(sim::EnvironmentKind::kWall);
    e.wall.angle_rad = angle_rad;
    e.wall.direction = 1.0;
    e.wall.stiffness_Nm_per_rad = 1.0e5;
    e.wall.damping_Nms_per_rad = 5.0;
    SetEnvironment(e);
  }

  const ControllerStatus& status() const { return dut_.status(); }
  const sim::PlantState& truth() const { return plant_.state(); }

  ActuatorConfig actuator_;
  sim::PlantSimConfig sim_;
  std::unique_ptr<sim::PlantSpring> truth_;
  sim::Plant plant_;
  SpringTable table_;
  Controller dut_;
  Feedback feedback_;
  MotorCommand last_;
  std::uint32_t sequence_ = 0;
  bool keep_alive_ = true;
  ActuatorCommand last_command_;
  int since_sent_ = 0;

 private:
  std::unique_ptr<sim::PlantSpring> MakeTruth() {
    std::string error;
    std::unique_ptr<sim::PlantSpring> spring = sim::MakePlantSpring(actuator_, sim_.spring, &error);
    EXPECT_NE(spring, nullptr) << error;
    if (spring == nullptr) {  // the test has failed; carry on with the closed form, not a crash
      spring = std::make_unique<sim::SmallDeflectionSpring>(SpringParamsFromConfig(actuator_));
    }
    return spring;
  }
};

}  // namespace vsa::testing
