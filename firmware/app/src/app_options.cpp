// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/app_options.h"

#include "vsa/cli/cli.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "vsa/app/hal_registry.h"

namespace vsa::app {
namespace {

using cli::Count;
CLI::Validator Positive() { return cli::Number("a number > 0", cli::AboveZero); }

// The command line, described once: parsing and --help both come from here.
void Describe(CLI::App& app, AppOptions& o) {
  std::string backends = "the HAL backend (default sim):";
  for (const HalBackend& b : HalBackends()) backends += std::string("\n  ") + b.name + ": " + b.help;
  app.name("vsa_firmware");
  app.description("vsa_firmware: the actuator's control loop (a fixed-rate read -> update -> write cycle)");
  app.get_formatter()->column_width(26);
  app.allow_extras();  // unknown options are reported with the allowed ones (see ParseAppOptions)
  // An option given again overrides (callers append their own to defaults), as before CLI11.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--config", o.config_path, "the actuator config (required)")->type_name("ACTUATOR.yaml");
  app.add_option("--hal", o.hal, backends)->type_name("NAME");
  app.add_option("--lcm-url", o.lcm_url,
                 "LCM for commands, telemetry and the sim HAL\n"
                 "(default udpm://239.255.76.67:7667?ttl=0&recv_buf_size=2097152)")
      ->type_name("URL");
  app.add_flag("--lockstep", o.lockstep,
               "no sleeping: the period from the config; the HAL's Read paces the loop\n"
               "(sim: the plant's answer; can: the drives' estimates, with lockstep drives)");
  app.add_option("--lockstep-timeout", o.lockstep_timeout_s,
                 "lockstep: longest wait for the plant's answer [s] (default 0.25)")
      ->type_name("S")
      ->check(Positive());
  app.add_option("--start-timeout", o.start_timeout_s, "longest wait for the HAL to come up [s] (default 5)")
      ->type_name("S")
      ->check(Positive());
  app.add_option("--cycles", o.cycles, "run N cycles, then exit 0")
      ->type_name("N")
      ->check(Count(1, UINT64_MAX, "a whole number >= 1"));
  app.add_option("--duration", o.duration_s, "run S seconds (of simulated time in lockstep), then exit 0")
      ->type_name("S")
      ->check(Positive());
  app.add_option("--telemetry-rate-hz", o.telemetry_rate_hz,
                 "telemetry rate [Hz], a divisor of control.rate_hz (default control.telemetry_rate_hz)")
      ->type_name("HZ")
      ->check(Positive());
  app.add_option("--rt-priority", o.rt_priority,
                 "SCHED_FIFO priority of the control thread, 1..99; 0: none\n"
                 "(default 80 in real time, none in lockstep)")
      ->type_name("N")
      ->check(Count(0, 99, "a whole number 0..99 (0: no SCHED_FIFO)"));
  app.add_flag_callback("--no-mlockall", [&o] { o.mlock = false; }, "do not lock the process's memory");
  app.add_option("--iface", o.iface, "--hal can: the SocketCAN interface")->type_name("NAME");
  app.add_option("--can-config", o.can_config, "--hal can: the CAN bus config")->type_name("FILE");
  app.add_option("--calibration", o.calibration,
                 "the calibration kept on the board (encoder zeros, a homed screw offset): loaded at\n"
                 "start if it exists (one made for another config, edited or cut short is not used:\n"
                 "the firmware starts uncalibrated and says why),\n"
                 "written anew after a zero or a homing (the service: /var/lib/vsa/calibration.yaml)")
      ->type_name("FILE");
  app.add_option("--spring-table", o.spring_table,
                 "run this spring table file (vsa_table_gen --config ACTUATOR.yaml --table-out FILE)\n"
                 "instead of the compiled-in table; one that fails a check (format, checksum,\n"
                 "grid, values, another config's spring section) stops the start")
      ->type_name("FILE");
  app.add_option_function<std::string>(
         "--spring-table-if-present",
         [&o](const std::string& path) {
           o.spring_table = path;
           o.spring_table_if_present = true;
         },
         "as --spring-table where FILE exists; where it does not, the compiled-in table\n"
         "(the service: /etc/vsa/spring_table.bin, which vsa flash --config ships)")
      ->type_name("FILE");
  app.add_option("--replay", o.replay,
                 "submit the operator commands of an LCM log at the cycles it took them\n"
                 "(VSA_COMMAND + VSA_EVENTS, as `vsa record` or a script writes them);\n"
                 "deterministic in lockstep; live commands are taken as well")
      ->type_name("LOG");
  app.add_option("--command-key", o.command_key,
                 "only commands signed (HMAC-SHA256) with this key pass: 64 hex digits,\n"
                 "mode 0600 or stricter (host_tools/vsa keygen --out FILE); without it,\n"
                 "commands are unauthenticated")
      ->type_name("FILE");
  app.add_option("--command-window", o.command_window_s,
                 "with --command-key: a command's utime may differ this much from the wall\n"
                 "clock, and none from before the start passes [s] (default 2)")
      ->type_name("S")
      ->check(Positive());
  app.footer("Bad arguments exit with status 2, naming the option and what it allows.");
}


std::string Hz(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

std::string AppUsage() {
  AppOptions unused;
  CLI::App app;
  Describe(app, unused);
  return app.help();
}

AppOptionsParse ParseAppOptions(int argc, const char* const* argv) {
  AppOptionsParse out;
  AppOptions& o = out.options;
  CLI::App app;
  Describe(app, o);
  switch (cli::Parse(app, argc, argv, &out.error)) {
    case cli::Outcome::kHelp:
      o.help = true;
      out.ok = true;
      return out;
    case cli::Outcome::kError:
      return out;
    case cli::Outcome::kRun:
      break;
  }
  if (o.config_path.empty()) {
    out.error = "--config ACTUATOR.yaml is required (e.g. config/default_actuator.yaml)";
    return out;
  }
  if (app.count("--spring-table") > 0 && app.count("--spring-table-if-present") > 0) {
    out.error = "--spring-table and --spring-table-if-present exclude each other (name one table file)";
    return out;
  }
  if (o.cycles != 0 && o.duration_s > 0.0) {
    out.error = "--cycles and --duration exclude each other (give one limit)";
    return out;
  }
  out.ok = true;
  return out;
}

int TelemetryDecimation(double rate_hz, double telemetry_rate_hz, std::string* error) {
  const double ratio = rate_hz / telemetry_rate_hz;
  const double whole = std::round(ratio);
  if (!(telemetry_rate_hz > 0.0) || whole < 1.0 || std::abs(ratio - whole) > 1e-9 * ratio) {
    *error = "telemetry rate " + Hz(telemetry_rate_hz) + " Hz: must be control.rate_hz (" + Hz(rate_hz) +
             " Hz) divided by a whole number >= 1, e.g. " + Hz(rate_hz) + ", " + Hz(rate_hz / 2) + " or " +
             Hz(rate_hz / 10);
    return 0;
  }
  return static_cast<int>(whole);
}

}  // namespace vsa::app
