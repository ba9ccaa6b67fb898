// SPDX-License-Identifier: Apache-2.0
// vsa_bench_control: the control core's cycle time (goal <= 2 us on the dev VM), per mode, over
// feedback recorded from a closed-loop run; and, as a counter, the full-range stiffness change time
// measured against the simulated plant (elastica truth, generated table as the estimate).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

#include "vsa/sim/hal_link.h"
#include "vsa/control/controller.h"
#include "vsa/sim/plant.h"
#include "vsa/sim/plant_spring_factory.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/spring_table.h"

namespace vsa {
namespace {

constexpr double kDt_s = 0.001;
constexpr std::size_t kRecorded = 4096;

sim::PlantSimConfig NoisySim() {
  sim::PlantSimConfig s;
  s.sensors.position_noise_counts = 0.3;
  s.sensors.motor1_velocity_noise_rad_per_s = 0.01;
  s.sensors.motor2_velocity_noise_rad_per_s = 0.2;
  s.sensors.link_velocity_noise_rad_per_s = 0.005;
  return s;
}

// The controller and plant in lockstep: feedback -> Update -> Step.
class Loop {
 public:
  Loop()
      : truth_(sim::MakePlantSpring(actuator_, sim_.spring, &error_)),
        plant_(actuator_, sim_, *truth_),
        table_(DefaultSpringTableData()),
        controller_(actuator_, table_) {
    feedback_ = sim::ToFeedback(plant_.Sense());
  }
  bool ok() const { return truth_ != nullptr && controller_.config_ok(); }
  void Cycle() {
    const MotorCommand command = controller_.Update(feedback_, kDt_s);
    plant_.Step(kDt_s, sim::ToDriveInput(command));
    feedback_ = sim::ToFeedback(plant_.Sense());
  }
  CommandReason Send(ActuatorCommand command) {
    command.sequence = ++sequence_;
    return controller_.Submit(command, sequence_);
  }
  static ActuatorCommand Position(double equilibrium_rad, double k_Nm_per_rad) {
    ActuatorCommand c;
    c.mode = static_cast<std::uint8_t>(Mode::kPosition);
    c.equilibrium_rad = equilibrium_rad;
    c.stiffness_Nm_per_rad = k_Nm_per_rad;
    return c;
  }

  ActuatorConfig actuator_;
  sim::PlantSimConfig sim_ = NoisySim();
  std::string error_;
  std::unique_ptr<sim::PlantSpring> truth_;
  sim::Plant plant_;
  SpringTable table_;
  Controller controller_;
  Feedback feedback_;
  std::uint32_t sequence_ = 0;
};

// Feedback of a run that moves the equilibrium and the stiffness, to replay into a bare controller.
const std::array<Feedback, kRecorded>& Recorded() {
  static const std::array<Feedback, kRecorded> recorded = [] {
    std::array<Feedback, kRecorded> out{};
    Loop loop;
    loop.Cycle();
    loop.Send(Loop::Position(0.4, 600.0));
    for (std::size_t i = 0; i < kRecorded; ++i) {
      if (i == kRecorded / 2) loop.Send(Loop::Position(-0.2, 60.0));
      loop.Cycle();
      out[i] = loop.feedback_;
    }
    return out;
  }();
  return recorded;
}

void BenchCycle(benchmark::State& state, const ActuatorCommand& command) {
  const std::array<Feedback, kRecorded>& recorded = Recorded();
  const ActuatorConfig actuator;
  const SpringTable table(DefaultSpringTableData());
  Controller dut(actuator, table);
  dut.Update(recorded[0], kDt_s);
  ActuatorCommand enable = Loop::Position(0.0, 300.0);
  enable.sequence = 1;
  dut.Submit(enable, 0);
  dut.Update(recorded[1], kDt_s);
  ActuatorCommand c = command;
  c.sequence = 2;
  if (IsRefusal(dut.Submit(c, 0))) state.SkipWithError("command refused");
  std::size_t i = 2;
  std::uint64_t utime = recorded[kRecorded - 1].utime;
  for (auto _ : state) {
    Feedback fb = recorded[i];
    fb.utime = ++utime;  // always fresh: the replay wraps around
    benchmark::DoNotOptimize(dut.Update(fb, kDt_s));
    if (++i == kRecorded) i = 0;
    if ((i & 255u) == 0) {  // the operator's heartbeat, as in a real run
      ++c.sequence;
      dut.Submit(c, 0);
    }
  }
  if (dut.status().faults != 0) state.SkipWithError("the controller faulted during the replay");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_CyclePosition(benchmark::State& state) { BenchCycle(state, Loop::Position(0.3, 300.0)); }
BENCHMARK(BM_CyclePosition);

void BM_CycleTorque(benchmark::State& state) {
  ActuatorCommand c;
  c.mode = static_cast<std::uint8_t>(Mode::kTorque);
  c.stiffness_Nm_per_rad = 300.0;
  c.torque_Nm = 1.0;
  BenchCycle(state, c);
}
BENCHMARK(BM_CycleTorque);

void BM_CycleSweep(benchmark::State& state) {
  ActuatorCommand c;
  c.mode = static_cast<std::uint8_t>(Mode::kSweep);
  c.sweep_k_min_Nm_per_rad = 30.0;
  c.sweep_k_max_Nm_per_rad = 900.0;
  c.sweep_period_s = 1.0;
  BenchCycle(state, c);
}
BENCHMARK(BM_CycleSweep);

void BM_Submit(benchmark::State& state) {
  const ActuatorConfig actuator;
  const SpringTable table(DefaultSpringTableData());
  Controller dut(actuator, table);
  dut.Update(Recorded()[0], kDt_s);
  ActuatorCommand c = Loop::Position(0.3, 300.0);
  for (auto _ : state) {
    ++c.sequence;
    benchmark::DoNotOptimize(dut.Submit(c, 0));
  }
}
BENCHMARK(BM_Submit);

// Not a timing: the simulated time a full-range stiffness change takes (softest -> stiffest, until
// the plant's true stiffness is within 2 % of the target), reported as the counter change_s.
void BM_FullRangeStiffnessChangeInSim(benchmark::State& state) {
  double change_s = -1.0;
  for (auto _ : state) {
    Loop loop;
    if (!loop.ok()) {
      state.SkipWithError(loop.error_.c_str());
      return;
    }
    loop.Cycle();
    loop.Send(Loop::Position(0.0, 1.0));  // clamped to the softest
    for (int i = 0; i < 500; ++i) loop.Cycle();
    loop.Send(Loop::Position(0.0, 1e4));  // clamped to the stiffest
    const double target = loop.controller_.status().k_hi_Nm_per_rad;
    change_s = -1.0;
    for (int i = 1; i <= 2000 && change_s < 0.0; ++i) {
      loop.Cycle();
      if (std::fabs(loop.plant_.state().k_Nm_per_rad - target) <= 0.02 * target) change_s = i * kDt_s;
    }
  }
  state.counters["change_s"] = change_s;
}
BENCHMARK(BM_FullRangeStiffnessChangeInSim)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vsa

BENCHMARK_MAIN();
