// SPDX-License-Identifier: Apache-2.0
// vsa_can_loop_bench: the `socketcan` HAL's cycle against drives on a CAN interface (normally
// vsa_can_drives on vcan0, in the vcan VM). Prints numbers, asserts nothing:
//   - round trip: Write() of a cycle's torques until Read() returns with fresh estimates of all
//     three nodes (with lockstep drives: bus + drive process + one plant step), p50/p99/max;
//   - the loop rate reached (free-running with --rate-hz 0, or paced with clock_nanosleep);
//   - frames on the bus per cycle, and the load they make on a 1 Mbit/s bus at 135 bits per
//     worst-case frame, at the rate reached and at 1 kHz.
// usage: vsa_can_loop_bench --iface NAME --can-config PATH [--cycles N] [--rate-hz HZ] [--label TEXT]
//                           [--reenable 1]   (after measuring: disable, enable again, a few cycles)

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "vsa/hal/socketcan/can_bus_config_file.h"
#include "vsa/hal/socketcan/can_socket.h"
#include "vsa/hal/socketcan/socketcan_hal.h"
#include "vsa/rt/clock.h"

namespace {

constexpr double kBitsPerFrame = 135.0;  // worst-case classic frame, 8 data bytes, with stuffing
constexpr double kBusBitRate = 1.0e6;

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  std::string iface, config_path, label = "bench";
  int cycles = 2000;
  double rate_hz = 0.0;
  int reenable = 0;
  CLI::App app("vsa_can_loop_bench: the socketcan HAL's cycle against drives on a CAN interface");
  app.add_option("--iface", iface, "the SocketCAN interface (required)")->type_name("NAME")->required();
  app.add_option("--can-config", config_path, "the CAN bus config (required)")->type_name("PATH")->required();
  app.add_option("--cycles", cycles, "cycles to measure (default 2000)")->type_name("N")->check(CLI::Range(1, 100000000));
  app.add_option("--rate-hz", rate_hz, "loop rate [Hz]; 0: free-running (default)")
      ->type_name("HZ")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--label", label, "names the run in the output (default bench)")->type_name("TEXT");
  app.add_option("--reenable", reenable, "1: after measuring, disable, enable again, a few cycles (for captures)")
      ->type_name("0|1")
      ->check(CLI::IsMember({0, 1}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const vsa::CanBusConfigLoad load = vsa::LoadCanBusConfig(config_path);
  if (!load.ok) {
    std::fprintf(stderr, "vsa_can_loop_bench: %s\n", load.error.c_str());
    return 2;
  }
  vsa::SocketCanHal hal(iface, load.config, vsa::CanDriveSetup{});
  const char* reason = nullptr;
  if (!hal.Start(&reason)) {
    std::fprintf(stderr, "vsa_can_loop_bench: %s\n", reason);
    return 3;
  }
  const vsa::MotorCommand hold{0.0, 0.0, true};
  vsa::Feedback fb;
  for (int i = 0; i < 50; ++i) {  // warm-up: out of the bring-up transients
    hal.Write(hold);
    hal.Read(&fb);
  }
  const vsa::SocketCanHalStats before = hal.stats();
  std::vector<double> round_trip_us;
  round_trip_us.reserve(static_cast<std::size_t>(cycles));
  int stale = 0, unhealthy = 0;
  std::uint32_t health_seen = 0;
  const std::uint64_t period_ns = rate_hz > 0.0 ? static_cast<std::uint64_t>(1e9 / rate_hz) : 0;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const std::uint64_t start_us = vsa::rt::MonotonicUs();
  for (int i = 0; i < cycles; ++i) {
    const std::uint64_t t0 = vsa::rt::MonotonicUs();
    hal.Write(hold);
    hal.Read(&fb);
    round_trip_us.push_back(static_cast<double>(vsa::rt::MonotonicUs() - t0));
    stale += (fb.health & vsa::kHealthFeedbackStale) != 0;
    unhealthy += fb.health != 0;
    health_seen |= fb.health;
    if (period_ns != 0) {
      const std::uint64_t ns = static_cast<std::uint64_t>(next.tv_nsec) + period_ns;
      next.tv_sec += static_cast<time_t>(ns / 1000000000u);
      next.tv_nsec = static_cast<long>(ns % 1000000000u);
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    }
  }
  const double elapsed_s = static_cast<double>(vsa::rt::MonotonicUs() - start_us) * 1e-6;
  const vsa::SocketCanHalStats after = hal.stats();
  if (reenable != 0) {  // the state requests of a re-enable, on the bus (for captures)
    hal.Write(vsa::MotorCommand{});
    hal.Read(&fb);
    for (int i = 0; i < 20; ++i) {
      hal.Write(hold);
      hal.Read(&fb);
    }
  }
  hal.Stop();

  const double tx = static_cast<double>(after.socket.tx_frames - before.socket.tx_frames);
  const double rx = static_cast<double>(after.socket.rx_frames - before.socket.rx_frames);
  const double frames_per_cycle = (tx + rx) / cycles;
  const double rate = cycles / elapsed_s;
  const double load_at_rate = frames_per_cycle * kBitsPerFrame * rate / kBusBitRate;
  const double load_at_1khz = frames_per_cycle * kBitsPerFrame * 1000.0 / kBusBitRate;
  const double p50 = Percentile(round_trip_us, 0.5), p99 = Percentile(round_trip_us, 0.99);
  const double max = Percentile(round_trip_us, 1.0);
  const std::string target = rate_hz > 0.0 ? std::to_string(static_cast<int>(rate_hz)) + " Hz" : "free-running";
  std::printf("[%s] %d cycles in %.3f s: %.0f cycles/s (target %s)\n", label.c_str(), cycles, elapsed_s, rate,
              target.c_str());
  std::printf("[%s]   round trip Write -> fresh Read: p50 %.0f us, p99 %.0f us, max %.0f us\n", label.c_str(), p50, p99,
              max);
  std::printf("[%s]   stale reads %d, unhealthy %d (health bits seen 0x%x), tx overruns %llu\n", label.c_str(), stale,
              unhealthy, static_cast<unsigned>(health_seen),
              static_cast<unsigned long long>(after.socket.tx_overruns - before.socket.tx_overruns));
  std::printf("[%s]   frames/cycle %.2f (tx %.2f, rx %.2f): on 1 Mbit/s at 135 bit/frame %.1f %% at the rate reached, "
              "%.1f %% at 1 kHz; the bus alone allows %.0f Hz\n",
              label.c_str(), frames_per_cycle, tx / cycles, rx / cycles, 100.0 * load_at_rate, 100.0 * load_at_1khz,
              kBusBitRate / (kBitsPerFrame * frames_per_cycle));
  // One JSON object for scripts; the rounding is what the numbers can tell.
  const auto rounded = [](double v, double unit) { return std::round(v / unit) * unit; };
  nlohmann::ordered_json json;
  json["label"] = label;
  json["cycles"] = cycles;
  json["rate_hz"] = rounded(rate, 0.1);
  json["round_trip_us"] = {{"p50", rounded(p50, 0.1)}, {"p99", rounded(p99, 0.1)}, {"max", rounded(max, 0.1)}};
  json["stale"] = stale;
  json["frames_per_cycle"] = rounded(frames_per_cycle, 0.001);
  json["bus_load_at_rate"] = rounded(load_at_rate, 0.0001);
  json["bus_load_at_1khz"] = rounded(load_at_1khz, 0.0001);
  std::printf("%s\n", json.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
  return 0;
}
