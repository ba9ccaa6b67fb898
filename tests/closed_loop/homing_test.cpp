// SPDX-License-Identifier: Apache-2.0
// Homing the ball screw against the plant, in lockstep: the roller starts at a seeded random
// position in its travel, motor 2's encoder counts from 0 wherever it stands (an incremental
// encoder), and the controller homes at start-up (homing.at_startup) into the end stop at x_r_max.
// Over 20 seeds: homed within 0.05 mm of the truth, within 3 s, with the end stop's peak force
// bounded; then the stiffness the controller believes is the plant's within 1 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "closed_loop_rig.h"

namespace vsa::testing {
namespace {

// The end stop's peak force while homing. The roller meets the stop at the approach speed with the
// screw's reflected inertia, m = J_m2 (2 pi / lead)^2 = 49 kg, on the plant's stop of 1e8 N/m and
// 5e4 N s/m: v sqrt(m k) = 1.4 kN undamped at 20 mm/s, less with the damping.
constexpr double kStopForceBound_N = 1500.0;

struct HomingRun {
  bool homed = false;
  double seconds = 0.0;
  double peak_stop_force_N = 0.0;
  double x_r_error_m = 0.0;
  double start_x_r_m = 0.0;
  double k_error = 0.0;
  std::uint32_t faults = 0;
};

ActuatorConfig HomingActuator() {
  ActuatorConfig c = DefaultActuator();
  c.homing.required = 1;
  c.homing.at_startup = 1;
  return c;
}

sim::PlantSimConfig RandomStart(int seed) {
  sim::PlantSimConfig sim = NoisySimConfig();
  sim.initial.x_r_seed = seed;
  sim.sensors.motor2_encoder_absolute = 0;
  return sim;
}

HomingRun Home(int seed) {
  ClosedLoopRig rig(HomingActuator(), RandomStart(seed));
  HomingRun run;
  run.start_x_r_m = rig.truth().x_r_m;
  const double rad_per_m = 2.0 * std::numbers::pi / rig.actuator_.ball_screw.lead_m_per_rev;
  int cycles = 0;
  // Cycle(), not Tick(): no operator's heartbeat (it would be an idle command) during homing.
  while (cycles < ClosedLoopRig::Cycles(5.0)) {
    rig.Cycle();
    ++cycles;
    run.peak_stop_force_N = std::max(run.peak_stop_force_N, std::fabs(rig.truth().tau_roller_stop_Nm) * rad_per_m);
    if (rig.status().homed || rig.status().faults != 0) break;
  }
  run.seconds = cycles * ClosedLoopRig::kDt_s;
  run.homed = rig.status().homed;
  run.faults = rig.status().faults;
  run.x_r_error_m = rig.status().x_r_m - rig.truth().x_r_m;
  if (!run.homed) return run;
  // Then as the operator would: a stiffness, and what the controller believes of it.
  rig.Position(0.0, 300.0);
  rig.Run(1.0);
  run.k_error = rig.status().k_Nm_per_rad / rig.truth().k_Nm_per_rad - 1.0;
  return run;
}

TEST(Homing, TwentySeededStartsHomeWithinTolerance) {
  double lo = 1.0, hi = 0.0, worst_time = 0.0, worst_force = 0.0, worst_x = 0.0, worst_k = 0.0;
  for (int seed = 1; seed <= 20; ++seed) {
    const HomingRun run = Home(seed);
    SCOPED_TRACE(::testing::Message() << "seed " << seed << ", start x_r " << run.start_x_r_m * 1e3 << " mm");
    EXPECT_TRUE(run.homed);
    EXPECT_EQ(run.faults, 0u);
    EXPECT_LE(run.seconds, 3.0);
    EXPECT_LE(std::fabs(run.x_r_error_m), 0.05e-3);
    EXPECT_LE(run.peak_stop_force_N, kStopForceBound_N);
    EXPECT_LE(std::fabs(run.k_error), 0.01);
    lo = std::min(lo, run.start_x_r_m);
    hi = std::max(hi, run.start_x_r_m);
    worst_time = std::max(worst_time, run.seconds);
    worst_force = std::max(worst_force, run.peak_stop_force_N);
    worst_x = std::max(worst_x, std::fabs(run.x_r_error_m));
    worst_k = std::max(worst_k, std::fabs(run.k_error));
  }
  std::printf("homing over 20 seeded starts (x_r %.1f .. %.1f mm): worst time %.3f s, worst |x_r error| %.4f mm, "
              "peak stop force %.0f N, worst |k error| %.3f %%\n",
              lo * 1e3, hi * 1e3, worst_time, worst_x * 1e3, worst_force, worst_k * 100.0);
  EXPECT_LT(lo, 0.025);  // the starts cover the travel
  EXPECT_GT(hi, 0.045);
}

TEST(Homing, ItEndsIdleOnlyWithMotor2AtRestSoTheRollersStayWhereTheyBackedOff) {
  // The plant's screw has no loss without an axial load: a motor 2 left turning when the drives go
  // idle coasts the rollers back toward the stop (1.2 mm in 2 s, before homing waited for rest).
  ClosedLoopRig rig(HomingActuator(), RandomStart(3));
  for (int i = 0; i < ClosedLoopRig::Cycles(5.0) && !rig.status().homed; ++i) rig.Cycle();
  ASSERT_TRUE(rig.status().homed);
  EXPECT_EQ(rig.status().mode, Mode::kIdle);
  const double backed_off = rig.truth().x_r_m;
  for (int i = 0; i < ClosedLoopRig::Cycles(2.0); ++i) rig.Cycle();
  EXPECT_LE(std::fabs(rig.truth().x_r_m - backed_off), 0.1e-3) << "the rollers coasted after homing";
}

TEST(Homing, WithoutHomingTheIncrementalEncoderMisleadsTheStiffness) {
  // The reason homing exists: the same start taken as x_r = home_offset_m + count (the old
  // assumption) is off by the start's distance from home_offset_m.
  ActuatorConfig assumed = DefaultActuator();
  ClosedLoopRig rig(assumed, RandomStart(3));
  rig.Cycle();
  EXPECT_TRUE(rig.status().homed);  // homing.required 0: it believes the count
  EXPECT_GT(std::fabs(rig.status().x_r_m - rig.truth().x_r_m), 1e-3);
}

TEST(Homing, AJammedScrewNeverMeetsTheStopAndFaultsWithMotor2Idle) {
  // The screw turns but the nut never arrives: no end stop within the travel.
  ActuatorConfig c = HomingActuator();
  c.homing.stop_x_r_m = c.spring.x_r_max_m;
  sim::PlantSimConfig sim = RandomStart(5);
  sim.mechanism.roller_stop_stiffness_N_per_m = 1.0e-3;  // a stop that does not stop (broken coupling)
  sim.mechanism.roller_stop_damping_Ns_per_m = 0.0;
  ClosedLoopRig rig(c, sim);
  int cycles = 0;
  while (rig.status().faults == 0 && cycles < ClosedLoopRig::Cycles(5.0)) {
    rig.Cycle();
    ++cycles;
  }
  EXPECT_NE(rig.status().faults & kFaultHoming, 0u);
  EXPECT_FALSE(rig.status().homed);
  EXPECT_EQ(rig.status().mode, Mode::kIdle);
  const MotorCommand out = rig.Cycle();
  EXPECT_FALSE(out.enable);
  EXPECT_EQ(out.motor2_torque_Nm, 0.0);
}

}  // namespace
}  // namespace vsa::testing

namespace vsa::testing {
namespace {

// Encoder zeros: motor 1's and the link's encoders read with seeded offsets in (-pi, pi]; at rest,
// idle, the spring unloaded, the zero command makes the link read 0 and the deflection 0; after it
// the torque estimate -T matches the plant's spring torque as well as with encoders that read true.
struct TorqueRun {
  double estimate_error_Nm = 0.0;  // |T estimated - T true| while pushed
  double count_torque_Nm = 0.0;    // what one count of motor 1's encoder is in torque there
  double link_error_rad = 0.0;     // |q_l estimated - q_l true| after zeroing
};

TorqueRun Pushed(int offset_seed) {
  sim::PlantSimConfig sim = NoisySimConfig();
  sim.sensors.encoder_offset_seed = offset_seed;
  ClosedLoopRig rig(DefaultActuator(), sim);
  rig.keep_alive_ = false;
  rig.Run(0.05);
  ActuatorCommand zero;
  zero.mode = static_cast<std::uint8_t>(Mode::kZero);
  zero.clear_faults = true;  // offsets of up to pi are out of the link range and the deflection limit
  EXPECT_EQ(rig.Send(zero), CommandReason::kAccepted) << "offset seed " << offset_seed;
  rig.Run(0.01);
  EXPECT_EQ(rig.status().faults, 0u) << "offset seed " << offset_seed;
  TorqueRun run;
  run.link_error_rad = std::fabs(rig.status().q_l_rad - rig.truth().q_l_rad);
  rig.keep_alive_ = true;
  rig.EnableAt(200.0);
  rig.Push(1.5);
  rig.Run(1.0);
  EXPECT_EQ(rig.status().faults, 0u) << "offset seed " << offset_seed;
  run.estimate_error_Nm = std::fabs(rig.status().tau_spring_Nm - rig.truth().tau_spring_Nm);
  run.count_torque_Nm = rig.status().k_Nm_per_rad * 2.0 * std::numbers::pi / rig.actuator_.encoders.motor1_counts_per_rev;
  return run;
}

TEST(EncoderZeros, TwentySeededOffsetsZeroedGiveTheTorqueEstimateOfTrueEncoders) {
  const TorqueRun baseline = Pushed(0);
  double worst_torque = 0.0, worst_link = 0.0;
  for (int seed = 1; seed <= 20; ++seed) {
    const TorqueRun run = Pushed(seed);
    EXPECT_LE(run.link_error_rad, 1e-3) << "offset seed " << seed;
    // A zero taken anywhere is good to a count (the encoder quantises by floor): today's encoders,
    // that read 0 exactly at q = 0, are the luckiest case.
    EXPECT_LE(run.estimate_error_Nm, baseline.estimate_error_Nm + run.count_torque_Nm) << "offset seed " << seed;
    worst_torque = std::max(worst_torque, run.estimate_error_Nm);
    worst_link = std::max(worst_link, run.link_error_rad);
  }
  std::printf("encoder zeros over 20 seeded offsets: |T error| pushed with 1.5 N·m worst %.4f N·m (true encoders "
              "%.4f), |q_l error| after zeroing worst %.2e rad\n",
              worst_torque, baseline.estimate_error_Nm, worst_link);
}

TEST(EncoderZeros, WithoutZeroingTheDeflectionIsOffByTheOffsets) {
  sim::PlantSimConfig sim = NoisySimConfig();
  sim.sensors.encoder_offset_seed = 4;
  ClosedLoopRig rig(DefaultActuator(), sim);
  rig.keep_alive_ = false;
  rig.Run(0.05);
  // A deflection of the two offsets' difference: far past the stress limit (or at least off by it).
  EXPECT_GT(std::fabs(rig.status().delta_rad - rig.truth().delta_rad), 0.01);
}

}  // namespace
}  // namespace vsa::testing
