// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <string>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "plant_test_util.h"
#include "vsa/sim/small_deflection_spring.h"

// Counts every allocation of this binary, to prove Step() and Sense() never allocate. The
// replacement pairs malloc with free, which GCC cannot see through once it inlines them.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace vsa::sim {
namespace {

// A number for RecordProperty, with its digits (std::to_string would print 1e-9 as 0.000000).
std::string Text(double value) {
  std::ostringstream os;
  os.precision(6);
  os << value;
  return os.str();
}

using testing::SmallEnergy_J;
using testing::SmallK0;
using testing::SmallT;

constexpr double kSubstep_s = 1e-4;
constexpr double kHeld_kgm2 = 1e6;  // an inertia so large the shaft stays put: "held"
constexpr double kSeed1Start_m = 0.043116873326354027;  // InitialRollerPosition_m, x_r_seed 1, in 15 ... 55 mm

// A spring with an exact potential U = k0 (x0 / x_r)^3 delta^2 / 2, so energy must be conserved
// to the integrator's accuracy even while the roller moves: T = dU/ddelta, F_ax = -dU/dx_r.
class PotentialSpring final : public PlantSpring {
 public:
  PotentialSpring(double k0, double x0) : k0_(k0), x0_(x0) {}
  PlantSpringForces Evaluate(double delta, double x) const override {
    const double s = k0_ * std::pow(x0_ / x, 3);
    PlantSpringForces f;
    f.tau_Nm = s * delta;
    f.k_Nm_per_rad = s;
    f.F_ax_N = 1.5 * s * delta * delta / x;
    return f;
  }
  double Energy_J(double delta, double x) const { return 0.5 * k0_ * std::pow(x0_ / x, 3) * delta * delta; }
  const char* Name() const override { return "potential"; }

 private:
  double k0_, x0_;
};

class PlantTest : public ::testing::Test {
 protected:
  void Make(const PlantSpring* spring = nullptr) {
    dut_ = std::make_unique<Plant>(actuator_, sim_, spring != nullptr ? *spring : small_);
  }
  void Undamped() {
    actuator_.motor1.damping_Nms_per_rad = 0.0;
    actuator_.motor2.damping_Nms_per_rad = 0.0;
    actuator_.link.damping_Nms_per_rad = 0.0;
    actuator_.ball_screw.efficiency = 1.0;
  }
  void Start(double x_r_m, double motor1_rad, double link_rad) {
    ASSERT_TRUE(dut_->Reset(InitialStateConfig{x_r_m, motor1_rad, link_rad}).ok());
  }
  void Run(double duration_s, const DriveInput& command = {}, double dt_s = 1e-3) {
    const int n = static_cast<int>(std::lround(duration_s / dt_s));
    for (int i = 0; i < n; ++i) dut_->Step(dt_s, command);
  }
  double KineticEnergy_J() const {
    const PlantState& s = dut_->state();
    return 0.5 * (actuator_.motor1.inertia_kgm2 * s.dq_m1_rad_per_s * s.dq_m1_rad_per_s +
                  actuator_.motor2.inertia_kgm2 * s.dq_m2_rad_per_s * s.dq_m2_rad_per_s +
                  actuator_.link.inertia_kgm2 * s.dq_l_rad_per_s * s.dq_l_rad_per_s);
  }
  // Frequency of delta from its upward zero crossings over `duration_s`, stepping one substep.
  double OscillationHz(double duration_s) {
    std::vector<double> crossings;
    double prev = dut_->state().delta_rad;
    for (int i = 0; i < static_cast<int>(duration_s / kSubstep_s); ++i) {
      dut_->Step(kSubstep_s, DriveInput{});
      const double now = dut_->state().delta_rad;
      if (prev < 0.0 && now >= 0.0) crossings.push_back(dut_->state().time_s - kSubstep_s * now / (now - prev));
      prev = now;
    }
    if (crossings.size() < 3) return 0.0;
    return static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
  }

  ActuatorConfig actuator_;
  PlantSimConfig sim_ = testing::QuietSimConfig();
  SmallDeflectionSpring small_{SpringParamsFromConfig(actuator_)};
  std::unique_ptr<Plant> dut_;
};

TEST_F(PlantTest, StartsAtRestAtTheConfiguredInitialState) {
  sim_.initial = InitialStateConfig{0.025, 0.1, 0.12};
  Make();
  const PlantState& s = dut_->state();
  EXPECT_DOUBLE_EQ(s.x_r_m, 0.025);
  EXPECT_DOUBLE_EQ(s.q_m2_rad, (0.025 - 0.015) / (0.002 / testing::kTwoPi));
  EXPECT_DOUBLE_EQ(s.q_m1_rad, 0.1);
  EXPECT_DOUBLE_EQ(s.q_l_rad, 0.12);
  EXPECT_NEAR(s.delta_rad, 0.02, 1e-15);
  EXPECT_NEAR(s.tau_spring_Nm, SmallT(actuator_, 0.02, 0.025), 1e-12);
  EXPECT_EQ(s.time_s, 0.0);
  EXPECT_EQ(s.dq_l_rad_per_s, 0.0);
}

TEST_F(PlantTest, ConservesEnergyWithoutDampingOrLossesWhileTheRollerMoves) {
  Undamped();
  const PotentialSpring spring(200.0, 0.035);
  Make(&spring);
  Start(0.035, 0.0, 0.01);
  const double e0 = spring.Energy_J(0.01, 0.035);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {  // 1 s: about 39 periods of the 39 Hz mode
    dut_->Step(1e-3, DriveInput{});
    const PlantState& s = dut_->state();
    worst = std::max(worst, std::abs(KineticEnergy_J() + spring.Energy_J(s.delta_rad, s.x_r_m) - e0) / e0);
  }
  EXPECT_GT(dut_->state().x_r_m, 0.0355);  // the spring pushed the roller towards the free end
  EXPECT_LT(dut_->state().x_r_m, 0.055);   // and it has not reached the stop
  RecordProperty("energy_drift_rel", Text(worst));
  EXPECT_LT(worst, 1e-7);
}

TEST_F(PlantTest, ConservesEnergyWithTheClosedFormLawAtAHeldRoller) {
  Undamped();
  actuator_.motor2.inertia_kgm2 = kHeld_kgm2;
  Make();
  Start(0.035, 0.0, 0.03);
  const double e0 = SmallEnergy_J(actuator_, 0.03, 0.035);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    dut_->Step(1e-3, DriveInput{});
    const PlantState& s = dut_->state();
    worst = std::max(worst, std::abs(KineticEnergy_J() + SmallEnergy_J(actuator_, s.delta_rad, s.x_r_m) - e0) / e0);
  }
  RecordProperty("energy_drift_rel", Text(worst));
  EXPECT_LT(worst, 1e-7);
}

TEST_F(PlantTest, LinkOscillatesAtSqrtKOverJAgainstAHeldMotor1) {
  Undamped();
  actuator_.motor1.inertia_kgm2 = kHeld_kgm2;
  actuator_.motor2.inertia_kgm2 = kHeld_kgm2;
  Make();
  for (double x_r : {0.055, 0.015}) {
    Start(x_r, 0.0, 1e-3);
    const double expected = std::sqrt(SmallK0(actuator_, x_r) / actuator_.link.inertia_kgm2) / testing::kTwoPi;
    const double measured = OscillationHz(1.0);
    RecordProperty(x_r > 0.03 ? "soft_hz" : "stiff_hz", Text(measured));
    EXPECT_NEAR(measured, expected, 1e-4 * expected) << x_r;
  }
  // DESIGN's range: about 10 Hz at the soft end, 74 Hz at the stiff end.
  EXPECT_NEAR(std::sqrt(SmallK0(actuator_, 0.055) / 0.005) / testing::kTwoPi, 10.5, 0.1);
  EXPECT_NEAR(std::sqrt(SmallK0(actuator_, 0.015) / 0.005) / testing::kTwoPi, 73.5, 0.1);
}

TEST_F(PlantTest, ComesToRestAgainstAWallWhereSpringAndWallBalance) {
  actuator_.motor1.inertia_kgm2 = kHeld_kgm2;
  actuator_.motor2.inertia_kgm2 = kHeld_kgm2;
  sim_.environment.kind = static_cast<int>(EnvironmentKind::kWall);
  sim_.environment.wall = WallConfig{0.05, 1.0, 2000.0, 1.0};
  Make();
  Start(0.035, 0.1, 0.0);  // the spring pulls the link towards 0.1, through the wall at 0.05
  Run(3.0);
  // Expected rest: K (q - 0.05) = -T(q - q_m1), by Newton on the closed-form law (with the held
  // motor's and roller's final positions: "held" by a huge inertia still creeps a little).
  const PlantState& s = dut_->state();
  double q = 0.05;
  for (int i = 0; i < 50; ++i) {
    const double residual = 2000.0 * (q - 0.05) + SmallT(actuator_, q - s.q_m1_rad, s.x_r_m);
    const double slope = 2000.0 + SmallK0(actuator_, s.x_r_m) * std::cos(0.5 * (q - s.q_m1_rad));
    q -= residual / slope;
  }
  EXPECT_NEAR(s.q_l_rad, q, 1e-8);
  EXPECT_NEAR(s.q_m1_rad, 0.1, 1e-4);
  EXPECT_GT(s.q_l_rad, 0.05);
  EXPECT_NEAR(s.dq_l_rad_per_s, 0.0, 1e-5);
  EXPECT_LT(s.tau_env_Nm, 0.0);                       // the wall pushes the link back down
  EXPECT_NEAR(s.tau_env_Nm - s.tau_spring_Nm, 0.0, 1e-6);  // -T + tau_env = 0 on the link
}

TEST_F(PlantTest, DrivesSaturateAndLag) {
  // Saturation and lag alone: no torque-mode velocity roll-off (motor 1 nears its 20 rad/s in 5 ms).
  sim_.drives.motor1_vel_gain_Nm_per_rad_per_s = 0.0;
  sim_.drives.motor2_vel_gain_Nm_per_rad_per_s = 0.0;
  Make();
  const DriveInput hard{100.0, -1.0, true};
  dut_->Step(sim_.drives.lag_s, hard);  // one time constant
  EXPECT_NEAR(dut_->state().motor1_torque_Nm, 30.0 * (1.0 - std::exp(-1.0)), 1e-9);
  EXPECT_NEAR(dut_->state().motor2_torque_Nm, -0.1 * (1.0 - std::exp(-1.0)), 1e-12);
  dut_->Step(5e-3, hard);
  EXPECT_NEAR(dut_->state().motor1_torque_Nm, 30.0, 1e-6);
  EXPECT_NEAR(dut_->state().motor2_torque_Nm, -0.1, 1e-9);
  EXPECT_NEAR(dut_->Sense().motor1_torque_Nm, 30.0, 1e-6);  // the drive reports what it applies
  dut_->Step(kSubstep_s, DriveInput{100.0, -1.0, false});
  EXPECT_EQ(dut_->state().motor1_torque_Nm, 0.0);
  EXPECT_EQ(dut_->state().motor2_torque_Nm, 0.0);
}

TEST_F(PlantTest, TheDrivesHoldTheSpeedLimitsUnderFullTorque) {
  // Full torque on both motors for 0.1 s: motor 1 would reach 300 rad/s, motor 2 (0.1 N·m on
  // 5e-6 kg·m²) 2000 rad/s. The drives' torque-mode velocity limit holds each at its actuator speed
  // limit (20 and 600 rad/s), short of the drives' overspeed error and the firmware's (1.2 times).
  Make();
  Start(0.015, 0.0, 0.0);  // the roller at the clamp end: 40 mm of travel ahead at 1.9 m/s
  double m1_max = 0.0, m2_max = 0.0;
  for (int i = 0; i < 100; ++i) {
    dut_->Step(1e-3, DriveInput{30.0, 0.1, true});
    m1_max = std::max(m1_max, dut_->state().dq_m1_rad_per_s);
    m2_max = std::max(m2_max, dut_->state().dq_m2_rad_per_s);
    if (dut_->state().x_r_m > 0.05) break;
  }
  // The roll-off is proportional: an outside torque (here the link dragging motor 1 through the
  // spring) pushes a little past the limit, by that torque / vel_gain, as on an ODrive.
  EXPECT_GT(m1_max, 0.95 * 20.0);
  EXPECT_LE(m1_max, 20.0 * 1.05);
  EXPECT_GT(m2_max, 0.95 * 600.0);
  EXPECT_LE(m2_max, 600.0 * 1.001);
  EXPECT_EQ(dut_->drive_error(0), 0u);
  EXPECT_EQ(dut_->drive_error(1), 0u);
  // Lowering the limit below the speed it runs at trips the overspeed error (past 1.2 * 10 rad/s).
  dut_->SetDriveLimits(0, 10.0, 2.0);
  dut_->Step(1e-3, DriveInput{30.0, 0.0, true});
  EXPECT_EQ(dut_->drive_error(0), kDriveErrorVelocityLimitViolation);
  // From rest, Set_Limits (as the CAN master sends them) of 2 A are 4 N·m on motor 1.
  Start(0.035, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(dut_->drive(0).config().torque_limit_Nm, 4.0);
  double applied_max = 0.0;
  for (int i = 0; i < 50; ++i) {
    dut_->Step(1e-3, DriveInput{-30.0, 0.0, true});
    applied_max = std::max(applied_max, std::abs(dut_->state().motor1_torque_Nm));
  }
  EXPECT_LE(applied_max, 4.0 + 1e-9);
  EXPECT_GT(applied_max, 3.9);
}

TEST_F(PlantTest, EndStopsHoldTheRollerInsideItsTravel) {
  Make();
  Start(0.035, 0.0, 0.0);
  double highest = 0.0, lowest = 1.0;
  for (const double torque : {0.1, -0.1}) {
    for (int i = 0; i < 500; ++i) {  // full motor-2 torque, crashing into the stop
      dut_->Step(1e-3, DriveInput{0.0, torque, true});
      highest = std::max(highest, dut_->state().x_r_m);
      lowest = std::min(lowest, dut_->state().x_r_m);
    }
    const PlantState& s = dut_->state();
    const double limit = torque > 0 ? actuator_.spring.x_r_max_m : actuator_.spring.x_r_min_m;
    // At rest against the stop: the penetration that balances the motor, F / K = 3 µm.
    const double push_N = 0.1 / (0.002 / testing::kTwoPi);
    EXPECT_NEAR(s.x_r_m, limit + (torque > 0 ? 1 : -1) * push_N / 1e8, 1e-8) << torque;
    EXPECT_NEAR(s.dx_r_m_per_s, 0.0, 1e-6) << torque;
    EXPECT_NEAR(s.tau_roller_stop_Nm, -torque, 1e-6) << torque;
  }
  RecordProperty("worst_overtravel_m", Text(std::max(highest - 0.055, 0.015 - lowest)));
  // Crashing at full speed (about 0.5 m/s) the stop gives a little, never the leaf's length.
  EXPECT_LT(highest, actuator_.spring.x_r_max_m + 0.5e-3);
  EXPECT_GT(lowest, actuator_.spring.x_r_min_m - 0.5e-3);
}

TEST_F(PlantTest, LinkRangeStopsHoldTheLink) {
  actuator_.link.position_max_rad = 0.2;
  actuator_.motor1.inertia_kgm2 = kHeld_kgm2;
  actuator_.motor2.inertia_kgm2 = kHeld_kgm2;
  Make();
  Start(0.015, 0.3, 0.15);  // the stiff spring pulls the link to 0.3, past its range
  Run(2.0);
  EXPECT_GT(dut_->state().q_l_rad, 0.2);
  EXPECT_LT(dut_->state().q_l_rad, 0.2 + 0.05);
  EXPECT_NEAR(dut_->state().tau_link_stop_Nm, dut_->state().tau_spring_Nm, 1e-3);
}

TEST_F(PlantTest, ADeflectedSpringBackDrivesMotor2TowardsTheFreeEnd) {
  actuator_.motor1.inertia_kgm2 = kHeld_kgm2;
  actuator_.link.inertia_kgm2 = kHeld_kgm2;
  Make();
  Start(0.035, 0.0, 0.1);
  EXPECT_GT(dut_->state().F_ax_N, 0.0);
  EXPECT_GT(dut_->state().tau_screw_Nm, 0.0);
  Run(0.01);
  EXPECT_GT(dut_->state().dx_r_m_per_s, 0.0);
  EXPECT_GT(dut_->state().x_r_m, 0.035 + 10e-6);
  // The same the other way: the sign of delta does not matter.
  Start(0.035, 0.0, -0.1);
  Run(0.01);
  EXPECT_GT(dut_->state().x_r_m, 0.035 + 10e-6);
}

// spring.leaf_break_s / leaf_break_count: from that plant time (n - count) / n of the leaves
// carry the spring's torque, stiffness and axial force; before it, and with 0 (never), the plant
// is the unbroken one bit for bit. A leaf_break disturbance (the fault schedule's) does the same.
TEST_F(PlantTest, ALeafBreaksAtItsTimeAndTheSpringKeepsTheRestOfItsLeaves) {
  Make();
  Start(0.035, 0.0, 0.05);
  Run(0.02);
  const PlantState unbroken = dut_->state();
  sim_.spring.leaf_break_s = 0.0105;
  sim_.spring.leaf_break_count = 1;
  auto broken = std::make_unique<Plant>(actuator_, sim_, small_);
  ASSERT_TRUE(broken->Reset(InitialStateConfig{0.035, 0.0, 0.05}).ok());
  for (int i = 0; i < 10; ++i) broken->Step(1e-3, DriveInput{});
  Make();
  Start(0.035, 0.0, 0.05);
  Run(0.01);
  EXPECT_EQ(broken->state().q_l_rad, dut_->state().q_l_rad);  // before the break: the same plant, bit for bit
  EXPECT_EQ(broken->state().tau_spring_Nm, dut_->state().tau_spring_Nm);
  EXPECT_EQ(broken->SpringShare(0.0104), 1.0);
  EXPECT_EQ(broken->SpringShare(0.0105), 7.0 / 8.0);
  for (int i = 0; i < 10; ++i) broken->Step(1e-3, DriveInput{});
  const PlantState& s = broken->state();
  const PlantSpringForces truth = small_.Evaluate(s.delta_rad, s.x_r_m);
  EXPECT_DOUBLE_EQ(s.tau_spring_Nm, 7.0 / 8.0 * truth.tau_Nm);
  EXPECT_DOUBLE_EQ(s.k_Nm_per_rad, 7.0 / 8.0 * truth.k_Nm_per_rad);
  EXPECT_DOUBLE_EQ(s.F_ax_N, 7.0 / 8.0 * truth.F_ax_N);
  EXPECT_DOUBLE_EQ(s.F_leaf_N, truth.F_leaf_N);
  EXPECT_NE(s.q_l_rad, unbroken.q_l_rad);
  // 0, the shipped value: never.
  sim_.spring.leaf_break_s = 0.0;
  Make();
  EXPECT_EQ(dut_->SpringShare(1e9), 1.0);
  // The fault schedule's disturbance, on top of the config's; all leaves broken: nothing left.
  PlantDisturbance d;
  d.broken_leaves = 3;
  dut_->SetDisturbance(d);
  EXPECT_EQ(dut_->SpringShare(0.0), 5.0 / 8.0);
  d.broken_leaves = 9;
  dut_->SetDisturbance(d);
  EXPECT_EQ(dut_->SpringShare(0.0), 0.0);
}

TEST_F(PlantTest, ScrewLossesOpposeTheMotion) {
  actuator_.motor1.inertia_kgm2 = kHeld_kgm2;
  actuator_.link.inertia_kgm2 = kHeld_kgm2;
  Make();
  const double screw = 0.002 / testing::kTwoPi, eta = actuator_.ball_screw.efficiency;
  Start(0.035, 0.0, 0.1);
  Run(0.02);  // back-driven: the motor gets efficiency * F_ax * lead / 2 pi
  ASSERT_GT(dut_->state().dq_m2_rad_per_s, 20.0);
  EXPECT_NEAR(dut_->state().tau_screw_Nm / (dut_->state().F_ax_N * screw), eta, 1e-6);
  Start(0.035, 0.0, 0.1);
  Run(0.01, DriveInput{0.0, -0.1, true});  // the motor drives against it: F_ax lead / 2 pi / efficiency
  ASSERT_LT(dut_->state().dq_m2_rad_per_s, -20.0);
  EXPECT_NEAR(dut_->state().tau_screw_Nm / (dut_->state().F_ax_N * screw), 1.0 / eta, 1e-6);
}

TEST_F(PlantTest, HoldingTheRollerAtZeroDeflectionNeedsNoTorque) {
  Make();
  Start(0.035, 0.2, 0.2);
  const double x_r_m = dut_->state().x_r_m;
  Run(1.0);
  const PlantState& s = dut_->state();
  EXPECT_EQ(s.F_ax_N, 0.0);
  EXPECT_EQ(s.tau_screw_Nm, 0.0);
  EXPECT_EQ(s.x_r_m, x_r_m);
  EXPECT_EQ(s.motor2_torque_Nm, 0.0);
  EXPECT_EQ(s.dq_m2_rad_per_s, 0.0);
}

TEST_F(PlantTest, SenseReportsTheEncodersAndThePlantTime) {
  Make();
  Start(0.035, 0.0, 0.05);
  Run(0.012, DriveInput{1.0, 0.0, true});
  const SensorReadings fb = dut_->Sense();
  const PlantState& s = dut_->state();
  EXPECT_EQ(fb.utime_us, 12000u);
  EXPECT_NEAR(fb.link.position_rad, s.q_l_rad, testing::kTwoPi / 131072);
  EXPECT_LE(fb.link.position_rad, s.q_l_rad);
  EXPECT_NEAR(fb.motor1.position_rad, s.q_m1_rad, testing::kTwoPi / 16384);
  EXPECT_NEAR(fb.motor2.position_rad, s.q_m2_rad, testing::kTwoPi / 4096);
  EXPECT_EQ(fb.link.velocity_rad_per_s, s.dq_l_rad_per_s);
}

TEST_F(PlantTest, LatencyDelaysFeedbackByTheConfiguredAmount) {
  Make();
  Plant prompt(actuator_, sim_, small_);
  sim_.sensors.feedback_latency_s = 2e-3;
  Plant late(actuator_, sim_, small_);
  std::vector<SensorReadings> history;
  for (int i = 0; i < 200; ++i) {
    const DriveInput c{5.0 * std::sin(0.05 * i), 0.05 * std::cos(0.03 * i), true};
    prompt.Step(1e-3, c);
    late.Step(1e-3, c);
    history.push_back(prompt.Sense());
    const SensorReadings fb = late.Sense();
    if (i >= 2) {
      const SensorReadings& then = history[static_cast<std::size_t>(i - 2)];
      ASSERT_EQ(fb.utime_us, then.utime_us) << i;
      ASSERT_EQ(fb.link.position_rad, then.link.position_rad) << i;
      ASSERT_EQ(fb.motor2.position_rad, then.motor2.position_rad) << i;
      ASSERT_EQ(fb.motor1.velocity_rad_per_s, then.motor1.velocity_rad_per_s) << i;
      ASSERT_EQ(fb.motor1_torque_Nm, then.motor1_torque_Nm) << i;
    }
  }
  EXPECT_EQ(late.state().time_s, prompt.state().time_s);  // only the feedback is late
}

TEST_F(PlantTest, StepsOfAnyLengthAdvanceTimeToRoundOff) {
  Make();
  dut_->Step(0.00025, DriveInput{});  // not a whole number of substeps: 3 of 83.3 µs
  EXPECT_NEAR(dut_->state().time_s, 0.00025, 1e-15);
  EXPECT_EQ(dut_->state().substeps, 3u);
  for (int i = 0; i < 10000; ++i) dut_->Step(1e-3, DriveInput{});
  EXPECT_NEAR(dut_->state().time_s, 10.00025, 1e-12);
  dut_->Step(0.0, DriveInput{});
  dut_->Step(-1.0, DriveInput{});
  dut_->Step(std::nan(""), DriveInput{});
  EXPECT_NEAR(dut_->state().time_s, 10.00025, 1e-12);
}

TEST_F(PlantTest, EnvironmentCanChangeAtRunTime) {
  Make();
  Start(0.035, 0.0, 0.0);
  EnvironmentConfig push;
  push.kind = static_cast<int>(EnvironmentKind::kTorqueProfile);
  push.torque_profile.point_count = 2;
  push.torque_profile.points[0] = {0.0, 0.0};
  push.torque_profile.points[1] = {1.0, 2.0};
  ASSERT_TRUE(dut_->SetEnvironment(push).ok());
  Run(0.5);
  EXPECT_NEAR(dut_->state().tau_env_Nm, 1.0, 1e-12);
  EnvironmentConfig bad = push;
  bad.kind = 9;
  const ConfigError error = dut_->SetEnvironment(bad);
  EXPECT_STREQ(error.field, "environment.kind");
  EXPECT_EQ(dut_->environment().kind, push.kind);  // unchanged
}

TEST_F(PlantTest, ResetRefusesAStateOutsideTheMechanism) {
  Make();
  EXPECT_STREQ(dut_->Reset(InitialStateConfig{0.010, 0.0, 0.0}).field, "initial.x_r_m");
  EXPECT_STREQ(dut_->Reset(InitialStateConfig{0.035, 0.0, 4.0}).field, "initial.link_rad");
  EXPECT_DOUBLE_EQ(dut_->state().x_r_m, sim_.initial.x_r_m);
}

TEST_F(PlantTest, AnAbsoluteMotor2EncoderReportsTheBallScrewFrame) {
  Make();  // sensors.motor2_encoder_absolute = 1, the default
  Start(0.025, 0.0, 0.0);
  EXPECT_EQ(dut_->motor2_encoder_origin_rad(), 0.0);
  const double q_m2 = (0.025 - 0.015) / (0.002 / testing::kTwoPi);
  EXPECT_DOUBLE_EQ(dut_->state().q_m2_rad, q_m2);
  const SensorReadings fb = dut_->Sense();
  EXPECT_NEAR(fb.motor2.position_rad, q_m2, testing::kTwoPi / 4096);
  EXPECT_LE(fb.motor2.position_rad, q_m2);
}

TEST_F(PlantTest, AnIncrementalMotor2EncoderReadsZeroAtResetWhereverTheRollerStarts) {
  sim_.sensors.motor2_encoder_absolute = 0;
  Make();
  const double count_rad = testing::kTwoPi / 4096;
  for (const double x_r_m : {0.015, 0.0237, 0.035, 0.055}) {
    Start(x_r_m, 0.0, 0.0);
    const PlantState& s = dut_->state();
    EXPECT_DOUBLE_EQ(s.x_r_m, x_r_m);  // the truth stays in the ball screw's frame
    EXPECT_DOUBLE_EQ(s.q_m2_rad, (x_r_m - 0.015) / (0.002 / testing::kTwoPi));
    EXPECT_EQ(dut_->motor2_encoder_origin_rad(), s.q_m2_rad) << x_r_m;
    EXPECT_EQ(dut_->Sense().motor2.position_rad, 0.0) << x_r_m;
    // It follows the shaft by the true difference (to one count, floored), both ways.
    const double torque_Nm = x_r_m < 0.035 ? 0.02 : -0.02;
    Run(0.05, DriveInput{0.0, torque_Nm, true});
    const double moved_rad = s.q_m2_rad - dut_->motor2_encoder_origin_rad();
    EXPECT_GT(std::abs(moved_rad), 3.0) << x_r_m;  // about 1.6 mm of roller
    const SensorReadings fb = dut_->Sense();
    EXPECT_NEAR(fb.motor2.position_rad, moved_rad, count_rad) << x_r_m;
    EXPECT_LE(fb.motor2.position_rad, moved_rad) << x_r_m;
    EXPECT_EQ(fb.motor2.velocity_rad_per_s, s.dq_m2_rad_per_s) << x_r_m;  // velocity unaffected
  }
}

TEST_F(PlantTest, IncrementalAndAbsoluteEncodersDifferOnlyByTheOriginOfMotor2) {
  Make();
  Start(0.03, 0.0, 0.05);
  sim_.sensors.motor2_encoder_absolute = 0;
  Plant incremental(actuator_, sim_, small_);
  ASSERT_TRUE(incremental.Reset(InitialStateConfig{0.03, 0.0, 0.05}).ok());
  const double origin_rad = incremental.motor2_encoder_origin_rad();
  EXPECT_DOUBLE_EQ(origin_rad, (0.03 - 0.015) / (0.002 / testing::kTwoPi));
  for (int i = 0; i < 300; ++i) {
    const DriveInput c{2.0 * std::sin(0.02 * i), 0.03 * std::cos(0.05 * i), true};
    dut_->Step(1e-3, c);
    incremental.Step(1e-3, c);
    ASSERT_EQ(incremental.state().q_m2_rad, dut_->state().q_m2_rad) << i;  // the same truth
    ASSERT_EQ(incremental.state().x_r_m, dut_->state().x_r_m) << i;
    const SensorReadings a = dut_->Sense(), b = incremental.Sense();
    ASSERT_NEAR(b.motor2.position_rad, a.motor2.position_rad - origin_rad, testing::kTwoPi / 4096 + 1e-9) << i;
    ASSERT_EQ(b.motor2.velocity_rad_per_s, a.motor2.velocity_rad_per_s) << i;
    ASSERT_EQ(b.motor1.position_rad, a.motor1.position_rad) << i;
    ASSERT_EQ(b.link.position_rad, a.link.position_rad) << i;
  }
}

TEST_F(PlantTest, Motor2PositionModeTargetsItsEncodersFrame) {
  sim_.sensors.motor2_encoder_absolute = 0;
  Make();
  Start(0.03, 0.0, 0.0);
  const double origin_rad = dut_->motor2_encoder_origin_rad();
  DriveInput hold;
  hold.enable = true;
  hold.motor2_mode = DriveMode::kPosition;
  hold.motor2_pos_rad = 20.0;  // 6.4 mm on from where it stood at Reset
  Run(1.0, hold);
  EXPECT_NEAR(dut_->state().q_m2_rad - origin_rad, 20.0, 1e-3);
  EXPECT_NEAR(dut_->Sense().motor2.position_rad, 20.0, testing::kTwoPi / 4096);
  EXPECT_NEAR(dut_->state().x_r_m, 0.03 + 20.0 * 0.002 / testing::kTwoPi, 1e-6);
}

TEST_F(PlantTest, SeededStartsAreDistinctInsideTheTravelAndRepeatable) {
  Make();
  const double lo = actuator_.spring.x_r_min_m, hi = actuator_.spring.x_r_max_m;
  std::vector<double> starts;
  for (int seed = 1; seed <= 20; ++seed) {
    ASSERT_TRUE(dut_->Reset(InitialStateConfig{0.035, 0.0, 0.0, seed}).ok()) << seed;
    const double x_r_m = dut_->state().x_r_m;
    EXPECT_GE(x_r_m, lo) << seed;
    EXPECT_LE(x_r_m, hi) << seed;
    EXPECT_NEAR(x_r_m, InitialRollerPosition_m(InitialStateConfig{0.035, 0.0, 0.0, seed}, lo, hi), 1e-15) << seed;
    EXPECT_EQ(dut_->state().dq_m2_rad_per_s, 0.0);
    starts.push_back(x_r_m);
  }
  std::vector<double> sorted = starts;
  std::sort(sorted.begin(), sorted.end());
  RecordProperty("seeds_1_to_20_lowest_start_m", Text(sorted.front()));
  RecordProperty("seeds_1_to_20_highest_start_m", Text(sorted.back()));
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "two seeds, one start";
  EXPECT_LT(sorted.front(), 0.025);  // spread over the travel, 15 ... 55 mm
  EXPECT_GT(sorted.back(), 0.045);
  // The same seed, the same start: again, in another plant, and from the sim config.
  for (int seed = 1; seed <= 20; ++seed) {
    ASSERT_TRUE(dut_->Reset(InitialStateConfig{0.035, 0.0, 0.0, seed}).ok());
    EXPECT_EQ(dut_->state().x_r_m, starts[static_cast<std::size_t>(seed - 1)]) << seed;
  }
  sim_.initial.x_r_seed = 3;
  Plant other(actuator_, sim_, small_);
  EXPECT_EQ(other.state().x_r_m, starts[2]);
  // Pinned: the draw is integer arithmetic (xoshiro256**), the same on every machine.
  EXPECT_DOUBLE_EQ(InitialRollerPosition_m(InitialStateConfig{0.035, 0.0, 0.0, 1}, 0.015, 0.055), kSeed1Start_m);
}

TEST_F(PlantTest, SeedZeroStartsAtTheConfiguredRoller) {
  sim_.initial = InitialStateConfig{0.0421, 0.0, 0.0, 0};
  Make();
  EXPECT_EQ(dut_->state().x_r_m, 0.0421);
  EXPECT_EQ(InitialRollerPosition_m(sim_.initial, 0.015, 0.055), 0.0421);
}

TEST_F(PlantTest, ASeededStartWithAnIncrementalEncoderReadsZero) {
  sim_.sensors.motor2_encoder_absolute = 0;
  sim_.initial.x_r_seed = 11;
  Make();
  EXPECT_NE(dut_->state().x_r_m, sim_.initial.x_r_m);
  EXPECT_EQ(dut_->motor2_encoder_origin_rad(), dut_->state().q_m2_rad);
  EXPECT_EQ(dut_->Sense().motor2.position_rad, 0.0);
}

TEST_F(PlantTest, ResetRefusesANegativeSeedOrARollerOutsideTheTravelEvenWhenSeeded) {
  Make();
  EXPECT_STREQ(dut_->Reset(InitialStateConfig{0.035, 0.0, 0.0, -1}).field, "initial.x_r_seed");
  EXPECT_STREQ(dut_->Reset(InitialStateConfig{0.010, 0.0, 0.0, 5}).field, "initial.x_r_m");
  EXPECT_DOUBLE_EQ(dut_->state().x_r_m, sim_.initial.x_r_m);
}

TEST_F(PlantTest, StepAndSenseNeverAllocate) {
  sim_.sensors.feedback_latency_s = 1e-3;
  sim_.sensors.link_velocity_noise_rad_per_s = 0.01;
  sim_.environment.kind = static_cast<int>(EnvironmentKind::kWall);
  Make();
  Start(0.035, 0.0, 0.0);
  const long before = g_allocations.load();
  for (int i = 0; i < 2000; ++i) {
    const SensorReadings fb = dut_->Sense();
    dut_->Step(1e-3, DriveInput{10.0 * (0.6 - fb.link.position_rad), 0.01, true});
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace vsa::sim
