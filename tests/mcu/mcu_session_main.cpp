// SPDX-License-Identifier: Apache-2.0
// The Cortex-M4F target harness (qemu-system-arm -M mps2-an386, semihosting): the portable core as
// the firmware runs it (the config, the generated spring table, the controller) replays a host
// closed-loop session (session_data.h) and checks that its MotorCommand matches the host
// controller's every cycle within 1e-9 relative. Prints the figures: instructions per
// Controller::Update (median, max; SysTick under -icount shift=0), where they go (spring table
// calls timed through a forwarding SpringModel, the control components and libm timed alone), per
// mode; libm here against the host's, bit for bit; the float spring lookup against the double table
// (float_spring_probe.h); the stack's high-water mark and the heap used at initialisation.
// Exit status 0 only when every command (and every command outcome) matched.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "float_spring_probe.h"
#include "session_data.h"
#include "vsa/control/controller.h"
#include "vsa/control/link_load_observer.h"
#include "vsa/control/motor1_loop.h"
#include "vsa/control/roller_servo.h"
#include "vsa/control/roller_target.h"
#include "vsa/control/setpoint_shaper.h"
#include "vsa/mcu/runtime.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/spring_table.h"
#include "vsa/spring/spring_table_check.h"

namespace vsa {
namespace {

using namespace mcu_session;

constexpr double kRelativeTolerance = 1e-9;
constexpr int kMaxCycles = 8192;

std::uint32_t g_milli_instr_per_tick = 40000;  // replaced by the calibration
std::uint32_t g_read_overhead_ticks = 0;

double Instructions(std::uint64_t ticks) {
  return static_cast<double>(ticks) * static_cast<double>(g_milli_instr_per_tick) / 1000.0;
}

// newlib-nano's printf has no floating point, and newlib's dtoa would allocate (after the heap is
// sealed that is fatal, by design): numbers are printed through these instead.
struct Text {
  char s[32];
};
/// Rounded to an integer.
Text Int(double v) {
  Text t;
  std::snprintf(t.s, sizeof t.s, "%ld", std::lround(v));
  return t;
}
/// One decimal.
Text Fixed1(double v) {
  Text t;
  const long tenths = std::lround(v * 10.0);
  std::snprintf(t.s, sizeof t.s, "%s%ld.%ld", tenths < 0 ? "-" : "", std::labs(tenths) / 10, std::labs(tenths) % 10);
  return t;
}
/// Three significant digits, scientific ("1.23e-12"; "0" for zero).
Text Sci(double v) {
  Text t;
  if (v == 0.0 || !std::isfinite(v)) {
    std::snprintf(t.s, sizeof t.s, "%s", v == 0.0 ? "0" : "nan/inf");
    return t;
  }
  int e = static_cast<int>(std::floor(std::log10(std::fabs(v))));
  long m = std::lround(std::fabs(v) / std::pow(10.0, e) * 100.0);
  if (m >= 1000) {
    m /= 10;
    ++e;
  }
  std::snprintf(t.s, sizeof t.s, "%s%ld.%02lde%d", v < 0 ? "-" : "", m / 100, m % 100, e);
  return t;
}
std::uint64_t Bits(double v) {
  std::uint64_t b;
  __builtin_memcpy(&b, &v, sizeof b);
  return b;
}

/// Forwards to the real table and adds up the time spent in each kind of call.
class TimedSpring final : public SpringModel {
 public:
  explicit TimedSpring(const SpringModel& inner) : inner_(inner) {}
  SpringState Evaluate(double delta_rad, double x_r_m) const override {
    const std::uint32_t t0 = mcu::TickNow();
    const SpringState s = inner_.Evaluate(delta_rad, x_r_m);
    Add(&evaluate_, t0);
    return s;
  }
  double DeltaMax(double x_r_m) const override {
    const std::uint32_t t0 = mcu::TickNow();
    const double d = inner_.DeltaMax(x_r_m);
    Add(&delta_max_, t0);
    return d;
  }
  SpringInverse InverseStiffness(double k, double delta_rad) const override {
    const std::uint32_t t0 = mcu::TickNow();
    const SpringInverse i = inner_.InverseStiffness(k, delta_rad);
    Add(&inverse_, t0);
    return i;
  }
  const char* Name() const override { return inner_.Name(); }

  struct Tally {
    std::uint64_t ticks = 0;
    std::uint32_t calls = 0;
  };
  mutable Tally evaluate_, delta_max_, inverse_;

 private:
  static void Add(Tally* t, std::uint32_t t0) {
    const std::uint32_t dt = mcu::TicksBetween(t0, mcu::TickNow());
    t->ticks += dt > g_read_overhead_ticks ? dt - g_read_overhead_ticks : 0;
    ++t->calls;
  }
  const SpringModel& inner_;
};

bool Close(double target, double host, double* rel) {
  const double diff = std::fabs(target - host);
  const double scale = std::max(std::fabs(target), std::fabs(host));
  *rel = diff == 0.0 ? 0.0 : diff / std::max(scale, 1e-300);
  return *rel <= kRelativeTolerance || diff <= 1e-300;
}

// Static storage: nothing of the session lives on the stack or the heap.
std::uint32_t g_ticks[kMaxCycles];
std::uint8_t g_mode[kMaxCycles];  // the mode after each Update
std::uint32_t g_mode_ticks[kMaxCycles];

struct Replay {
  double max_rel = 0.0;
  int max_rel_cycle = -1;
  int mismatches = 0;
  int not_bitwise = 0;
  int first_not_bitwise = -1;
  int reason_mismatches = 0;
};

/// Runs the whole session on `dut`; records each Update's ticks when `ticks` is given.
Replay RunSession(Controller& dut, std::uint32_t* ticks) {
  Replay r;
  int next_command = 0;
  for (int i = 0; i < kCycleCount; ++i) {
    while (next_command < kCommandCount && kCommands[next_command].cycle == i) {
      const SessionCommand& c = kCommands[next_command++];
      if (dut.Submit(c.command, c.now_us) != c.host_reason) ++r.reason_mismatches;
    }
    const std::uint32_t t0 = mcu::TickNow();
    const MotorCommand cmd = dut.Update(kFeedback[i], kDt_s);
    const std::uint32_t t1 = mcu::TickNow();
    if (ticks != nullptr) {
      const std::uint32_t dt = mcu::TicksBetween(t0, t1);
      ticks[i] = dt > g_read_overhead_ticks ? dt - g_read_overhead_ticks : 0;
      g_mode[i] = static_cast<std::uint8_t>(dut.status().mode);
    }
    const HostCommand& host = kHostCommand[i];
    double rel1 = 0.0, rel2 = 0.0;
    const bool ok1 = Close(cmd.motor1_torque_Nm, host.motor1_torque_Nm, &rel1);
    const bool ok2 = Close(cmd.motor2_torque_Nm, host.motor2_torque_Nm, &rel2);
    if (!ok1 || !ok2 || cmd.enable != host.enable) {
      if (r.mismatches < 5) {
        std::printf("  cycle %d: target bits (%016llx, %016llx, %d) host (%016llx, %016llx, %d)\n", i,
                    static_cast<unsigned long long>(Bits(cmd.motor1_torque_Nm)),
                    static_cast<unsigned long long>(Bits(cmd.motor2_torque_Nm)), cmd.enable,
                    static_cast<unsigned long long>(Bits(host.motor1_torque_Nm)),
                    static_cast<unsigned long long>(Bits(host.motor2_torque_Nm)), host.enable);
      }
      ++r.mismatches;
    }
    if (cmd.motor1_torque_Nm != host.motor1_torque_Nm || cmd.motor2_torque_Nm != host.motor2_torque_Nm) {
      if (r.not_bitwise++ == 0) r.first_not_bitwise = i;
    }
    const double rel = std::max(rel1, rel2);
    if (rel > r.max_rel) {
      r.max_rel = rel;
      r.max_rel_cycle = i;
    }
  }
  return r;
}

template <typename F>
double MedianInstructions(F&& body, int repeats) {
  static std::uint32_t samples[64];
  const int n = std::min(repeats, 64);
  for (int i = 0; i < n; ++i) {
    const std::uint32_t t0 = mcu::TickNow();
    body(i);
    const std::uint32_t dt = mcu::TicksBetween(t0, mcu::TickNow());
    samples[i] = dt > g_read_overhead_ticks ? dt - g_read_overhead_ticks : 0;
  }
  std::nth_element(samples, samples + n / 2, samples + n);
  return Instructions(samples[n / 2]);
}

volatile double g_sink = 0.0;


int Main() {
  std::printf("vsa-mcu session: Cortex-M4F, %d cycles, %d operator commands (%s)\n", kCycleCount, kCommandCount,
              kScript);
  if (kCycleCount > kMaxCycles) {
    std::printf("vsa-mcu session: FAIL: %d cycles, room for %d\n", kCycleCount, kMaxCycles);
    return 1;
  }

  // Initialisation: everything the control path needs, then the heap is sealed.
  ActuatorConfig config;
  ConfigValues values{kConfigValues, kConfigValueCount};
  config.Visit(values);
  if (values.next != kConfigValueCount) {
    std::printf("vsa-mcu session: FAIL: config has %d fields, the session %d\n", values.next, kConfigValueCount);
    return 1;
  }
  static const SpringTableCheck check = CheckSpringTableMatches(DefaultSpringTableData(), config);
  if (!check.ok) {
    std::printf("vsa-mcu session: FAIL: %s\n", check.message);
    return 1;
  }
  static const SpringTable table(DefaultSpringTableData());
  static Controller dut(config, table);
  static TimedSpring timed(table);
  static Controller profiled(config, timed);
  static Motor1Loop motor1(config);
  if (!dut.config_ok()) {
    std::printf("vsa-mcu session: FAIL: the controller refused the config\n");
    return 1;
  }
  mcu::SealHeap();

  mcu::StartTickCounter();
  g_milli_instr_per_tick = mcu::CalibrateMilliInstructionsPerTick();
  {
    const std::uint32_t t0 = mcu::TickNow();
    g_read_overhead_ticks = mcu::TicksBetween(t0, mcu::TickNow());
  }
  std::printf("  SysTick: %u.%03u instructions per tick (calibrated on a 2,000,000-instruction loop), "
              "timer read %u ticks\n",
              static_cast<unsigned>(g_milli_instr_per_tick / 1000), static_cast<unsigned>(g_milli_instr_per_tick % 1000),
              static_cast<unsigned>(g_read_overhead_ticks));

  // 1. The session, timed; the stack painted afresh, to see what the control cycle alone needs.
  const std::size_t init_stack = mcu::StackHighWaterBytes();
  mcu::RepaintStack();
  const Replay r = RunSession(dut, g_ticks);
  const std::size_t cycle_stack = mcu::StackHighWaterBytes();
  std::uint64_t total = 0;
  std::uint32_t max_ticks = 0;
  int max_cycle = 0;
  for (int i = 0; i < kCycleCount; ++i) {
    total += g_ticks[i];
    if (g_ticks[i] > max_ticks) {
      max_ticks = g_ticks[i];
      max_cycle = i;
    }
  }
  for (int i = 0; i < kCycleCount; ++i) g_mode_ticks[i] = g_ticks[i];
  std::uint32_t* const mid = g_ticks + kCycleCount / 2;
  std::nth_element(g_ticks, mid, g_ticks + kCycleCount);
  const double median = Instructions(*mid), maximum = Instructions(max_ticks);
  const double mean = Instructions(total) / kCycleCount;
  // Median and max per mode, from the copy taken before nth_element reordered g_ticks.
  double mode_median[kModeCount] = {}, mode_max[kModeCount] = {};
  int mode_cycles[kModeCount] = {};
  static std::uint32_t by_mode[kMaxCycles];
  for (int m = 0; m < kModeCount; ++m) {
    int n = 0;
    for (int i = 0; i < kCycleCount; ++i) {
      if (g_mode[i] == m) by_mode[n++] = g_mode_ticks[i];
    }
    mode_cycles[m] = n;
    if (n == 0) continue;
    std::nth_element(by_mode, by_mode + n / 2, by_mode + n);
    mode_median[m] = Instructions(by_mode[n / 2]);
    mode_max[m] = Instructions(*std::max_element(by_mode, by_mode + n));
  }

  // 2. The same session through the timed spring: where the instructions go.
  const Replay r2 = RunSession(profiled, nullptr);
  const auto per_cycle = [](const TimedSpring::Tally& t) { return Instructions(t.ticks) / kCycleCount; };
  const auto per_call = [](const TimedSpring::Tally& t) {
    return t.calls == 0 ? 0.0 : Instructions(t.ticks) / t.calls;
  };

  // 3. Pieces on their own: the LQR gain lookup and motor 1's loop, libm's double functions.
  const double gain_at = MedianInstructions(
      [&](int i) { g_sink = motor1.schedule().At(50.0 + 20.0 * i)(0, 0); }, 64);
  Motor1Input in;
  in.k_Nm_per_rad = 300.0;
  const double motor1_update = MedianInstructions(
      [&](int i) {
        in.q_m1_rad = 0.001 * i;
        g_sink = motor1.Update(in, kDt_s);
      },
      64);
    static LinkLoadObserver observer(config.link.inertia_kgm2, config.link.damping_Nms_per_rad,
                                   config.control.link_load_observer_hz);
  const double t_observer = MedianInstructions([&](int i) { observer.Update(0.1 * i, 0.01, kDt_s); }, 64);
  static RollerServo servo(config);
  servo.Reset(0.0);
  const double t_servo = MedianInstructions([&](int i) { g_sink = servo.Update(1.0 + 0.01 * i, 0.0, 0.0, 0.001, kDt_s); }, 64);
  static RollerTarget roller_target(config.control.roller_delta_filter_hz, config.control.roller_target_deadband_m);
  roller_target.Reset(0.0, 0.03);
  const double t_roller_target = MedianInstructions(
      [&](int i) {
        g_sink = roller_target.FilterDeflection(0.001 * i, kDt_s);
        g_sink = roller_target.Update(0.03 + 1e-4 * i, false, kDt_s);
      },
      64);
  static SetpointShaper shaper;
  shaper.Reset(0.0);
  ShaperLimits limits;
  limits.speed = config.control.equilibrium_speed_rad_per_s;
  limits.accel = config.control.equilibrium_accel_rad_per_s2;
  limits.smoothing_rad_per_s = config.control.equilibrium_smoothing_rad_per_s;
  const double t_shaper = MedianInstructions([&](int) { shaper.Step(0.3, kDt_s, limits); }, 64);

  // Single operations, 16 a sample (a tick is 40 instructions), inputs through volatiles.
  volatile double a = 1.2345, b = 0.9876, s = 0.25;
  const auto per_op = [](auto&& op) { return MedianInstructions([&](int) { for (int k = 0; k < 16; ++k) op(); }, 32) / 16.0; };
  const double t_add = per_op([&] { g_sink = a + b; });
  const double t_mul = per_op([&] { g_sink = a * b; });
  const double t_div = per_op([&] { g_sink = a / b; });
  const double t_sqrt = per_op([&] { g_sink = std::sqrt(a); });
  const double t_sin = per_op([&] { g_sink = std::sin(a); });
  const double t_asin = per_op([&] { g_sink = std::asin(s); });
  const double t_exp = per_op([&] { g_sink = std::exp(-b); });
  const double t_log = per_op([&] { g_sink = std::log(a); });
  volatile float af = 1.2345f, bf = 0.9876f;
  volatile float sink_f = 0.0f;
  const double t_fmul = per_op([&] { sink_f = af * bf; });
  const double t_fdiv = per_op([&] { sink_f = af / bf; });
  const double t_fexp = per_op([&] { sink_f = std::exp(-bf); });
  const double t_flog = per_op([&] { sink_f = std::log(af); });
  const double t_fsin = per_op([&] { sink_f = std::sin(af); });
  const double t_fpow = per_op([&] { sink_f = std::pow(af, bf); });

  // 4. The remedy, measured: the spring lookup in float against the double table, on the session's
  // own (delta, x_r) and on a 64 x 64 grid over the whole envelope.
  static FloatSpringProbe probe;
  const bool probe_ok = probe.Load(DefaultSpringTableData());
  double err_T = 0.0, err_k = 0.0, err_tau_d = 0.0;
  std::uint64_t ticks_double = 0, ticks_float = 0;
  int compared = 0, validity_differs = 0;
  const double lead = config.ball_screw.lead_m_per_rev, home = config.ball_screw.home_offset_m;
  const double x_min = config.spring.x_r_min_m, x_max = config.spring.x_r_max_m;
  const double T_floor = 1e-3 * table.Evaluate(0.999 * table.DeltaMax(x_min), x_min).tau_Nm;
  const auto compare = [&](double delta, double x_r) {
    std::uint32_t t0 = mcu::TickNow();
    const SpringState d = table.Evaluate(delta, x_r);
    ticks_double += mcu::TicksBetween(t0, mcu::TickNow());
    t0 = mcu::TickNow();
    const FloatSpring f = probe.Evaluate(static_cast<float>(delta), static_cast<float>(x_r));
    ticks_float += mcu::TicksBetween(t0, mcu::TickNow());
    if (d.valid != f.valid) ++validity_differs;
    if (!d.valid || !f.valid) return;
    ++compared;
    const auto rel = [](double approx, double exact, double floor) {
      return std::fabs(approx - exact) / std::max(std::fabs(exact), floor);
    };
    if (std::fabs(d.tau_Nm) > T_floor) err_T = std::max(err_T, rel(f.tau_Nm, d.tau_Nm, T_floor));
    err_k = std::max(err_k, rel(f.k_Nm_per_rad, d.k_Nm_per_rad, 1e-300));
    if (std::fabs(d.tau_d_Nm) > 1e-6) err_tau_d = std::max(err_tau_d, rel(f.tau_d_Nm, d.tau_d_Nm, 1e-6));
  };
  int calls = 0;
  if (probe_ok) {
    for (int i = 0; i < kCycleCount; ++i, ++calls) {
      const Feedback& f = kFeedback[i];
      compare(f.link.position_rad - f.motor1.position_rad, lead * (0.5 / 3.14159265358979323846) * f.motor2.position_rad + home);
    }
    for (int i = 0; i < 64; ++i) {
      const double x_r = x_min + (x_max - x_min) * i / 63.0;
      const double dmax = table.DeltaMax(x_r);
      for (int j = 0; j < 64; ++j, ++calls) compare(dmax * (-0.999 + 1.998 * j / 63.0), x_r);
    }
  }

  // 5. libm here against the host's, bit for bit, on the same arguments: what "not bit for bit" comes from.
  int libm_differs[kLibmFunctionCount] = {};
  double libm_max_rel[kLibmFunctionCount] = {};
  for (int i = 0; i < kLibmSampleCount; ++i) {
    double v[kLibmFunctionCount];
    EvaluateLibm(kLibm[i].x, v);
    for (int j = 0; j < kLibmFunctionCount; ++j) {
      if (v[j] != kLibm[i].values[j]) {
        ++libm_differs[j];
        libm_max_rel[j] = std::max(libm_max_rel[j], std::fabs(v[j] - kLibm[i].values[j]) / std::fabs(kLibm[i].values[j]));
      }
    }
  }

  const bool pass = r.mismatches == 0 && r.reason_mismatches == 0 && r2.mismatches == 0;
  std::printf("  commands: %d cycles compared, %d outside 1e-9 relative, %d not bit for bit (the first at cycle %d), "
              "max relative difference %s (cycle %d), %d operator-command outcomes differ\n",
              kCycleCount, r.mismatches, r.not_bitwise, r.first_not_bitwise, Sci(r.max_rel).s, r.max_rel_cycle,
              r.reason_mismatches);
  std::printf("  instructions per Controller::Update: median %s, max %s (cycle %d), mean %s; "
              "at 168 MHz and 1 kHz (1 instruction/cycle): median %s %%, max %s %% of the core\n",
              Int(median).s, Int(maximum).s, max_cycle, Int(mean).s, Fixed1(median / 168000.0 * 100.0).s,
              Fixed1(maximum / 168000.0 * 100.0).s);
  std::printf("  per mode (median / max instructions, cycles):");
  for (int m = 0; m < kModeCount; ++m) {
    if (mode_cycles[m] > 0) {
      std::printf(" %s %s / %s (%d)", ModeName(static_cast<Mode>(m)), Int(mode_median[m]).s, Int(mode_max[m]).s,
                  mode_cycles[m]);
    }
  }
  std::printf("\n");
  std::printf("  of which spring table (per Update, mean): Evaluate %s (%s calls x %s), DeltaMax %s "
              "(%s x %s), InverseStiffness %s (%s x %s)\n",
              Int(per_cycle(timed.evaluate_)).s, Fixed1(1.0 * timed.evaluate_.calls / kCycleCount).s,
              Int(per_call(timed.evaluate_)).s, Int(per_cycle(timed.delta_max_)).s,
              Fixed1(1.0 * timed.delta_max_.calls / kCycleCount).s, Int(per_call(timed.delta_max_)).s,
              Int(per_cycle(timed.inverse_)).s, Fixed1(1.0 * timed.inverse_.calls / kCycleCount).s,
              Int(per_call(timed.inverse_)).s);
  std::printf("  pieces (median instructions): GainSchedule::At %s, Motor1Loop::Update %s; double "
              "add %s, mul %s, div %s, sqrt %s, sin %s, exp %s, log %s (each with a load and a store)\n",
              Int(gain_at).s, Int(motor1_update).s, Int(t_add).s, Int(t_mul).s, Int(t_div).s, Int(t_sqrt).s,
              Int(t_sin).s, Int(t_exp).s, Int(t_log).s);
  std::printf("  more pieces: LinkLoadObserver::Update %s, RollerServo::Update %s, RollerTarget filter + update %s, "
              "SetpointShaper::Step %s\n",
              Int(t_observer).s, Int(t_servo).s, Int(t_roller_target).s, Int(t_shaper).s);
  std::printf("  double asin %s (Evaluate computes phi; the controller never uses it); float (the FPU): mul %s, "
              "div %s, exp %s, log %s, sin %s, pow %s\n",
              Int(t_asin).s, Fixed1(t_fmul).s, Fixed1(t_fdiv).s, Int(t_fexp).s, Int(t_flog).s, Int(t_fsin).s,
              Int(t_fpow).s);
  std::printf("  libm, target vs host on %d arguments, results not bit for bit (max relative difference):",
              kLibmSampleCount);
  for (int j = 0; j < kLibmFunctionCount; ++j) {
    std::printf(" %s %d (%s)%s", kLibmFunctionNames[j], libm_differs[j], Sci(libm_max_rel[j]).s,
                j + 1 < kLibmFunctionCount ? "," : "\n");
  }
  if (probe_ok) {
    std::printf("  float spring lookup vs the double table (%d points: the session's and a 64 x 64 grid; %d "
                "compared, validity differs at %d): %s instructions a call against %s; max relative error "
                "T %s (|T| > 0.1 %% of max), k %s, tau_d %s\n",
                calls, compared, validity_differs, Int(Instructions(ticks_float) / calls).s,
                Int(Instructions(ticks_double) / calls).s, Sci(err_T).s, Sci(err_k).s, Sci(err_tau_d).s);
  } else {
    std::printf("  float spring lookup: table larger than the probe's arrays, not measured\n");
  }
  std::printf("  memory: stack high-water (of %u bytes) %u in initialisation, %u in the session's cycles "
              "(the replay loop, Submit, Update); heap %u bytes (all at initialisation, then sealed)\n",
              static_cast<unsigned>(mcu::StackSizeBytes()), static_cast<unsigned>(init_stack),
              static_cast<unsigned>(cycle_stack), static_cast<unsigned>(mcu::HeapBytesAtSeal()));
  std::printf("vsa-mcu session: %s\n", pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}

}  // namespace
}  // namespace vsa

int main() { return vsa::Main(); }
