// SPDX-License-Identifier: Apache-2.0
// vsa_firmware: the composition root. Reads and checks the config (refusing a bad one before
// anything runs), loads or takes the spring table, builds the controller, the HAL backend and the
// LCM helper threads, then runs the fixed-rate loop until a limit or SIGINT/SIGTERM.
#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "vsa/app/app_options.h"
#include "vsa/app/app_queues.h"
#include "vsa/app/command_auth.h"
#include "vsa/app/control_loop.h"
#include "vsa/app/hal_registry.h"
#include "vsa/app/calibration_file.h"
#include "vsa/app/identity_source.h"
#include "vsa/app/lcm_links.h"
#include "vsa/app/realtime.h"
#include "vsa/app/service_notify.h"
#include "vsa/app/spring_table_file.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/control/controller.h"
#include "vsa/lcmtypes/default_url.h"
#include "vsa/rt/clock.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/spring_table.h"
#include "vsa/spring/spring_table_check.h"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void OnSignal(int) { g_stop.store(true); }

int Fail(const std::string& message) {
  std::fprintf(stderr, "vsa_firmware: error: %s\n", message.c_str());
  return 2;
}

// SIGINT/SIGTERM go to the control thread only: helper threads start with them blocked.
sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

unsigned long long Refused(const vsa::app::AppQueues& queues, vsa::lcm_bridge::LinkRefusal why) {
  return queues.link_refused[static_cast<std::size_t>(why)].load();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vsa;
  const app::AppOptionsParse parsed = app::ParseAppOptions(argc, argv);
  if (!parsed.ok) return Fail(parsed.error + "\n" + app::AppUsage());
  const app::AppOptions& options = parsed.options;
  if (options.help) {
    std::fputs(app::AppUsage().c_str(), stdout);
    return 0;
  }

  // Everything that can be refused is refused here, before any thread or bus exists.
  const ConfigLoad loaded = LoadActuatorConfig(options.config_path);
  if (!loaded.ok) return Fail(loaded.error);
  const ActuatorConfig& config = loaded.config;
  const ConfigError control = CheckControlConfig(config);
  if (!control.ok()) return Fail(options.config_path + ": " + control.field + ": " + control.message);
  // The spring table: a file named by --spring-table, read into storage allocated here, once, and
  // checked as the compiled-in table is (its parameters against the config's spring section) and
  // more (format, checksum, grid, values). A named file that fails stops the start: no fallback to
  // the compiled-in table, which runs only without the option (or with --spring-table-if-present
  // and no such file: then it is still held to the config, so a config made for another table is
  // refused as before).
  const SpringTableData* table_data = &DefaultSpringTableData();
  std::uint64_t table_hash = table_data->params_hash;  // the one held to the config (an identified table's base)
  app::SpringTableFileLoad table_file;
  std::string table_source;
  bool use_table_file = !options.spring_table.empty();
  if (use_table_file && options.spring_table_if_present) {
    std::error_code ec;
    use_table_file = std::filesystem::status(options.spring_table, ec).type() != std::filesystem::file_type::not_found;
  }
  if (use_table_file) {
    table_file = app::LoadSpringTableFile(options.spring_table, config);
    if (!table_file.table) return Fail(table_file.error);
    table_data = &table_file.table->data();
    table_hash = table_file.table->checked_params_hash();
    table_source = "file " + options.spring_table + " (" + app::SpringTableOriginName(table_file.table->origin()) +
                   ", from " + table_data->source + ", sha256 " + table_file.sha256 + ")";
  } else {
    const SpringTableCheck table = CheckSpringTableMatches(
        DefaultSpringTableData(), config,
        "rebuild with -DVSA_ACTUATOR_CONFIG=FILE, or run a table file made for this config (vsa_table_gen "
        "--config ACTUATOR.yaml --table-out FILE; vsa_firmware --spring-table FILE)");
    if (!table.ok) return Fail(options.config_path + ": " + table.message);
    table_source = "compiled-in (from " + std::filesystem::path(DefaultSpringTableData().source).filename().string() + ")";
    if (!options.spring_table.empty()) table_source += ": no " + options.spring_table;
  }
  std::fprintf(stderr, "vsa_firmware: spring table %s, hash 0x%016llx, %u x %u nodes\n", table_source.c_str(),
               static_cast<unsigned long long>(table_hash), static_cast<unsigned>(table_data->n_w),
               static_cast<unsigned>(table_data->n_X));
  std::string error;
  const double telemetry_rate_hz =
      options.telemetry_rate_hz > 0.0 ? options.telemetry_rate_hz : config.control.telemetry_rate_hz;
  const int decimation = app::TelemetryDecimation(config.control.rate_hz, telemetry_rate_hz, &error);
  if (decimation == 0) return Fail(error);
  app::CommandGateOptions gate;
  gate.window_us = static_cast<std::int64_t>(options.command_window_s * 1e6);
  if (!options.command_key.empty()) {
    const app::CommandKeyLoad key = app::LoadCommandKey(options.command_key);
    if (!key.ok) return Fail(key.error);
    gate.have_key = true;
    gate.key = key.key;
  }
  if (gate.have_key) {
    std::fprintf(stderr, "vsa_firmware: commands must be signed with the key in %s (window %g s)\n",
                 options.command_key.c_str(), options.command_window_s);
  } else {
    std::fprintf(stderr,
                 "vsa_firmware: warning: commands are unauthenticated: anyone on the LCM link can move the "
                 "actuator (--command-key FILE makes them signed)\n");
  }

  app::ServiceNotifyOptions notify;  // which latched faults stop feeding systemd's watchdog
  if (!app::ServiceNotifyOptionsFromEnvironment(&notify, &error)) return Fail(error);
  const std::string url = options.lcm_url.empty() ? kDefaultLcmUrl : options.lcm_url;
  app::HalArgs hal_args;
  hal_args.config = &config;
  hal_args.lcm_url = url;
  hal_args.lockstep = options.lockstep;
  hal_args.lockstep_timeout_s = options.lockstep_timeout_s;
  hal_args.start_timeout_s = options.start_timeout_s;
  hal_args.iface = options.iface;
  hal_args.can_config = options.can_config;
  std::unique_ptr<Hal> hal = app::MakeHal(options.hal, hal_args, &error);
  if (!hal) return Fail(error);
  // What runs, for the identity message (vsa ctl identity): build, file hashes, table, HAL (its
  // --hal name, as a unit's command line gives it).
  const std::string actuator = config.name.c_str();
  lcm_bridge::IdentityInfo identity;
  if (!app::MakeIdentityInfo({actuator, options.hal, options.config_path, options.can_config, table_hash,
                              table_source},
                             &identity, &error)) {
    return Fail(error);
  }

  // The calibration kept on the board. One that does not fit (another config, edited, cut short)
  // is not used: the firmware starts uncalibrated, as a fresh board, and says why (the log, the
  // identity), so that `vsa calibrate` can reach it; the next calibration replaces the file.
  const app::CalibrationLoad calibration =
      options.calibration.empty() ? app::CalibrationLoad{}
                                  : app::LoadCalibration(options.calibration, identity.config_hash, identity.can_config_hash);
  app::CalibrationRecord kept = calibration.record;
  if (calibration.outcome != app::CalibrationLoad::Outcome::kLoaded) {
    kept = app::CalibrationRecord{};
    kept.config_hash = identity.config_hash;
    kept.can_config_hash = identity.can_config_hash;
    kept.values.screw_offset_m = config.ball_screw.home_offset_m;
  }
  identity.calibration_hash = calibration.sha256;
  identity.calibration_status = options.calibration.empty() ? "no calibration file (--calibration)"
                                : calibration.outcome == app::CalibrationLoad::Outcome::kLoaded ? "loaded"
                                : calibration.outcome == app::CalibrationLoad::Outcome::kAbsent ? "none yet: uncalibrated"
                                                                                                : "refused: " + calibration.error;

  const SpringTable spring(*table_data);  // the loaded table goes the compiled-in one's way
  Controller controller(config, spring);
  controller.SetCalibration(kept.values);
  // The online stiffness check is armed on an identified table (docs/design.md, Plausibility).
  controller.SetSpringTableIdentified(use_table_file && table_file.table->origin() == app::SpringTableOrigin::kIdentified);
  app::CalibrationKeeper keeper(options.calibration, kept, calibration.sha256, config);
  if (calibration.outcome == app::CalibrationLoad::Outcome::kRefused) {
    std::fprintf(stderr, "vsa_firmware: warning: calibration not used, starting uncalibrated: %s\n",
                 calibration.error.c_str());
  } else if (!options.calibration.empty()) {
    std::fprintf(stderr, "vsa_firmware: calibration %s: %s\n", options.calibration.c_str(),
                 identity.calibration_status.c_str());
  }
  auto queues = std::make_unique<app::AppQueues>();
  app::ControlLoopOptions loop_options;
  loop_options.period_s = 1.0 / config.control.rate_hz;
  loop_options.lockstep = options.lockstep;
  loop_options.telemetry_decimation = decimation;
  loop_options.max_cycles = options.cycles;
  loop_options.duration_s = options.duration_s;
  app::ControlLoop loop(*hal, controller, *queues, loop_options);
  lcm_bridge::CommandLogLoad replay;
  if (!options.replay.empty()) {
    replay = lcm_bridge::LoadCommandLog(options.replay, actuator);
    if (!replay.ok) return Fail("--replay: " + replay.error);
    loop.SetSchedule(&replay.commands);
    std::fprintf(stderr, "vsa_firmware: replaying %zu commands from %s (cycles %llu..%llu; %zu never taken, %zu undecodable)\n",
                 replay.commands.size(), options.replay.c_str(),
                 static_cast<unsigned long long>(replay.commands.front().cycle),
                 static_cast<unsigned long long>(replay.commands.back().cycle), replay.unmatched, replay.undecodable);
  }
  gate.start_wall_us = app::WallClockUs();  // commands stamped before this start are refused
  app::CommandReceiver receiver(url, *queues, gate, actuator);
  app::TelemetryPublisher publisher(url, *queues, actuator);
  publisher.EnableIdentity(identity, std::max(0.5, 3.0 / telemetry_rate_hz));
  if (!options.calibration.empty()) publisher.KeepCalibration(&keeper);

  const sigset_t stop_signals = StopSignals();
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  if (!receiver.Start(&error) || !publisher.Start(&error)) {
    receiver.Stop();
    publisher.Stop();
    std::fprintf(stderr, "vsa_firmware: error: %s\n", error.c_str());
    return 1;
  }
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  pthread_sigmask(SIG_UNBLOCK, &stop_signals, nullptr);

  const int priority = options.rt_priority >= 0 ? options.rt_priority : (options.lockstep ? 0 : 80);
  const app::RealtimeSetup realtime = app::SetUpRealtime(priority, options.mlock);
  // The HAL last, right before the loop: a CAN bring-up leaves the drives in closed loop with their
  // watchdogs running, so nothing slow (threads, mlockall of the whole process) may come between.
  const char* reason = "";
  if (!hal->Start(&reason)) {
    std::fprintf(stderr, "vsa_firmware: error: HAL %s did not start: %s\n", hal->Name(), reason);
    receiver.Stop();
    publisher.Stop();
    return 1;
  }

  std::fprintf(stderr, "vsa_firmware: %s%s%sversion %s, hal %s%s, %g Hz, telemetry %g Hz, LCM %s, %s\n",
               actuator.empty() ? "" : "actuator ", actuator.c_str(), actuator.empty() ? "" : ", ",
               identity.version.c_str(), hal->Name(),
               options.lockstep ? " (lockstep)" : "", config.control.rate_hz, telemetry_rate_hz, url.c_str(),
               app::Describe(realtime).c_str());

  app::ServiceNotifier service(queues->heartbeat, notify);  // systemd: READY once the loop runs, WATCHDOG while healthy
  service.Start();
  const std::int64_t start_ns = rt::MonotonicNs();
  const std::uint64_t cycles = loop.Run(g_stop);
  service.Stop();  // STOPPING=1
  const double loop_s = 1e-9 * static_cast<double>(rt::MonotonicNs() - start_ns);

  hal->Stop();
  receiver.Stop();
  publisher.Stop();
  const lcm_bridge::LoopStats& s = loop.stats();
  std::fprintf(stderr,
               "vsa_firmware: stopped after %llu cycles in %.3f s (%.0f cycles/s): %llu overruns, worst "
               "lateness %.3f ms, worst compute %.3f ms, %llu telemetry sent (%llu dropped, %llu sends failed), %llu events dropped, "
               "%llu commands received (%llu dropped, %llu undecodable, %llu unsigned, %llu bad tag, %llu "
               "replayed, %llu expired, %llu sequence out of range), faults 0x%x\n",
               static_cast<unsigned long long>(cycles), loop_s,
               loop_s > 0.0 ? static_cast<double>(cycles) / loop_s : 0.0, static_cast<unsigned long long>(s.overruns),
               s.lateness_max_s * 1e3, s.compute_max_s * 1e3,
               static_cast<unsigned long long>(publisher.telemetry_sent()),
               static_cast<unsigned long long>(s.telemetry_dropped),
               static_cast<unsigned long long>(publisher.send_failures()),
               static_cast<unsigned long long>(s.events_dropped),
               static_cast<unsigned long long>(receiver.received()),
               static_cast<unsigned long long>(s.commands_dropped), Refused(*queues, lcm_bridge::LinkRefusal::kUndecodable),
               Refused(*queues, lcm_bridge::LinkRefusal::kUnsigned), Refused(*queues, lcm_bridge::LinkRefusal::kBadTag),
               Refused(*queues, lcm_bridge::LinkRefusal::kReplayed), Refused(*queues, lcm_bridge::LinkRefusal::kExpired),
               Refused(*queues, lcm_bridge::LinkRefusal::kSequenceOutOfRange), controller.status().faults);
  return 0;
}
