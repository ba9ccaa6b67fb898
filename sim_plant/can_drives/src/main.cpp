// SPDX-License-Identifier: Apache-2.0
// vsa_can_drives: the simulated plant as three ODrive nodes (motor 1, motor 2, link encoder)
// on a SocketCAN interface, speaking CAN Simple exactly as real drives would.

#include <poll.h>
#include <unistd.h>

#include "vsa/cli/cli.h"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>

#include "vsa/can/can_bus_config.h"
#include "vsa/can_drives/control_line.h"
#include "vsa/can_drives/drive_bank.h"
#include "vsa/can_drives/drive_nvm.h"
#include "vsa/can_drives/endpoint_store.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/hal/socketcan/can_bus_config_file.h"
#include "vsa/hal/socketcan/can_socket.h"
#include "vsa/hal/socketcan/drive_endpoints.h"
#include "vsa/rt/clock.h"
#include "vsa/sim/plant.h"
#include "vsa/sim/plant_config_file.h"
#include "vsa/sim/plant_spring_factory.h"

namespace vsa {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

struct Options {
  std::string iface;
  bool lockstep = false;
  double tick_hz = 0.0;  ///< --rate-hz
  std::string actuator_config = std::string(VSA_CONFIG_DIR) + "/default_actuator.yaml";
  std::string sim_config = std::string(VSA_CONFIG_DIR) + "/sim_plant.yaml";
  std::string can_config = std::string(VSA_CONFIG_DIR) + "/can_bus.yaml";
  bool small_spring = false;
  bool control_stdin = false;
  double duration_s = 0.0;
  std::string faults;
  DriveSettingsStart drive_settings = DriveSettingsStart::kConfigured;
  std::string nvm;              ///< --nvm: the drives' saved configurations (empty: none)
  std::string drive_endpoints;  ///< --drive-endpoints (empty: the CAN config's drive_endpoints)
};

CLI::Validator Positive() {
  return cli::Number("a number > 0", [](double v) { return v > 0.0 && v <= 1e9; });
}

// The command line, described once: parsing and --help both come from here.
void Describe(CLI::App& app, Options& o) {
  app.name("vsa_can_drives");
  app.description(
      "vsa_can_drives: the simulated plant as three ODrive nodes (motor 1, motor 2, link encoder)\n"
      "on a SocketCAN interface, speaking CAN Simple exactly as real drives would");
  app.get_formatter()->column_width(26);
  app.allow_extras();  // unknown options are reported with the allowed ones (see ParseArgs)
  // An option given again overrides (callers append their own to defaults), as before CLI11.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--iface", o.iface, "SocketCAN interface (vcan0, can0, ...) (required)")->type_name("NAME");
  app.add_flag("--lockstep", o.lockstep,
               "step the plant one control period per pair of torque commands\n"
               "(default: real time, in ticks of one control period)");
  app.add_option("--rate-hz", o.tick_hz, "real-time plant tick rate [Hz] (default: the actuator's control.rate_hz)")
      ->type_name("HZ")
      ->check(Positive());
  app.add_option("--config", o.actuator_config, "the actuator config (default: config/default_actuator.yaml)")
      ->type_name("ACTUATOR.yaml");
  app.add_option("--sim-config", o.sim_config, "the plant simulator's config (default: config/sim_plant.yaml)")
      ->type_name("SIM.yaml");
  app.add_option("--can-config", o.can_config, "the CAN bus config (default: config/can_bus.yaml)")
      ->type_name("FILE");
  app.add_flag("--small-spring", o.small_spring, "closed-form spring instead of the tabulated elastica (fast start-up)");
  app.add_flag("--control-stdin", o.control_stdin,
               "read test-control commands from stdin, answer on stdout\n"
               "(silence|resume TARGET, error|fault TARGET BITS, repair TARGET,\n"
               "stats, quit; EOF quits)");
  app.add_option("--faults", o.faults, "lockstep: faults on purpose, keyed to the cycle (a schedule vsa scenario writes)")
      ->type_name("FILE");
  app.add_option("--duration", o.duration_s, "exit after S seconds (default: run until SIGINT/SIGTERM)")
      ->type_name("S")
      ->check(Positive());
  app.add_option_function<std::string>(
         "--drive-settings",
         [&o](const std::string& v) {
           o.drive_settings = v == "factory" ? DriveSettingsStart::kFactory : DriveSettingsStart::kConfigured;
         },
         "the drives' settings at power-on: factory (the vendor's defaults,\n"
         "drives fresh from the box) or configured (what the firmware needs,\n"
         "as `vsa drives apply` leaves them) (default: configured)")
      ->type_name("factory|configured")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            return v == "factory" || v == "configured" ? "" : "must be factory or configured, got '" + v + "'";
          },
          ""));
  app.add_option("--nvm", o.nvm,
                 "the drives' saved configurations (JSON: {\"nodes\": {\"1\": {endpoint: value}}}):\n"
                 "loaded over --drive-settings if the file exists, written on save_configuration\n"
                 "(Reboot action 1) (default: none, saves kept until exit)")
      ->type_name("FILE");
  app.add_option("--drive-endpoints", o.drive_endpoints,
                 "the drives' endpoint file (flat_endpoints.json) (default: the CAN config's\n"
                 "drive_endpoints)")
      ->type_name("FILE");
  app.footer("Bad arguments exit with status 2, naming the option and what it allows.");
}


// 0: run; 1: --help was printed; 2: bad arguments, `error` says why.
int ParseArgs(int argc, char** argv, Options* o, std::string* usage, std::string* error) {
  CLI::App app;
  Describe(app, *o);
  *usage = app.help();
  switch (cli::Parse(app, argc, argv, error)) {
    case cli::Outcome::kHelp:
      return 1;
    case cli::Outcome::kError:
      return 2;
    case cli::Outcome::kRun:
      break;
  }
  if (o->iface.empty()) {
    *error = "--iface NAME is required";
    return 2;
  }
  return 0;
}

// The in-process plant, as the drives see it, with the plant-level faults of a schedule.
class PlantAdapter final : public DrivenPlant {
 public:
  PlantAdapter(sim::Plant* plant, const sim::FaultSchedule& faults) : plant_(plant), faults_(faults) {}
  void Step(double dt_s, const sim::DriveInput& input) override {
    faults_.BeforeStep(cycle_, plant_);
    plant_->Step(dt_s, input);
  }
  sim::SensorReadings Sense() override { return cycle_ > 0 ? faults_.Apply(cycle_, plant_->Sense()) : plant_->Sense(); }
  void SetCycle(std::int64_t cycle) override { cycle_ = cycle; }
  void SetDriveLimits(int motor, double vel_limit_rad_per_s, double current_limit_A) override {
    plant_->SetDriveLimits(motor, vel_limit_rad_per_s, current_limit_A);
  }
  void SetDriveGains(int motor, double pos_gain_per_s, double vel_gain_Nm_per_rad_per_s,
                     double vel_integrator_gain_Nm_per_rad) override {
    plant_->SetDriveGains(motor, pos_gain_per_s, vel_gain_Nm_per_rad_per_s, vel_integrator_gain_Nm_per_rad);
  }
  std::uint32_t DriveError(int motor) const override { return plant_->drive_error(motor); }
  void ClearDriveErrors(int motor) override { plant_->ClearDriveErrors(motor); }

 private:
  sim::Plant* plant_;
  sim::PlantFaults faults_;
  std::int64_t cycle_ = 0;
};

timespec ToTimespec(std::uint64_t us) {
  return timespec{static_cast<time_t>(us / 1000000u), static_cast<long>((us % 1000000u) * 1000u)};
}

// The bank's and the socket's counters, each node's state, and the plant's true roller position
// (x_r_nm, nanometres: what a test compares the firmware's homed estimate with).
void PrintStats(const DriveBank& bank, const CanSocket& socket, const sim::Plant& plant) {
  const DriveBankStats& s = bank.stats();
  const CanSocketStats& c = socket.stats();
  std::printf("stats steps=%llu late_ticks=%llu rx=%llu tx=%llu tx_overruns=%llu tx_errors=%llu ignored=%u x_r_nm=%lld",
              static_cast<unsigned long long>(s.steps), static_cast<unsigned long long>(s.late_ticks),
              static_cast<unsigned long long>(c.rx_frames), static_cast<unsigned long long>(c.tx_frames),
              static_cast<unsigned long long>(c.tx_overruns), static_cast<unsigned long long>(c.tx_errors),
              bank.frames_ignored(), static_cast<long long>(std::llround(plant.state().x_r_m * 1e9)));
  for (int i = 0; i < DriveBank::kNodes; ++i) {
    std::printf(" node%d=%s/0x%08x%s", static_cast<int>(bank.node(i).node_id()),
                odrive::AxisStateName(static_cast<std::uint8_t>(bank.node(i).state())),
                static_cast<unsigned>(bank.node(i).axis_error()), bank.silent(i) ? "/silent" : "");
  }
  std::printf("\n");
  std::fflush(stdout);
}

void SendAll(CanSocket* socket, DriveFrames* out) {
  for (const CanFrame& f : *out) socket->Send(f);
  out->Clear();
}

// Reads whatever stdin has and runs each complete line. False on EOF or quit.
bool ServeControl(DriveBank* bank, const CanSocket& socket, const sim::Plant& plant, std::string* pending) {
  char buf[256];
  const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
  if (n == 0) return false;
  if (n < 0) return errno == EINTR || errno == EAGAIN;
  pending->append(buf, static_cast<std::size_t>(n));
  for (auto nl = pending->find('\n'); nl != std::string::npos; nl = pending->find('\n')) {
    const std::string line = pending->substr(0, nl);
    pending->erase(0, nl + 1);
    ControlLine c;
    std::string error;
    if (!ParseControlLine(line, *bank, &c, &error)) {
      std::printf("error %s\n", error.c_str());
      std::fflush(stdout);
      continue;
    }
    switch (c.kind) {
      case ControlLine::Kind::kSilence: bank->SetSilent(c.index, true); break;
      case ControlLine::Kind::kResume: bank->SetSilent(c.index, false); break;
      case ControlLine::Kind::kError: bank->InjectError(c.index, c.bits); break;
      case ControlLine::Kind::kFault: bank->SetPersistentError(c.index, c.bits); break;
      case ControlLine::Kind::kRepair: bank->SetPersistentError(c.index, 0); break;
      case ControlLine::Kind::kStats: PrintStats(*bank, socket, plant); continue;
      case ControlLine::Kind::kQuit: return false;
    }
    std::printf("ok %s\n", line.c_str());
    std::fflush(stdout);
  }
  return true;
}

// Writes the configuration of every node whose save_configuration came since the last call.
void ServeSaves(const DriveBank& bank, DriveNvm* nvm, std::uint32_t (&seen)[DriveBank::kNodes]) {
  for (int i = 0; i < DriveBank::kNodes; ++i) {
    if (bank.saves(i) == seen[i]) continue;
    seen[i] = bank.saves(i);
    std::string error;
    if (!nvm->enabled()) {
      std::fprintf(stderr, "vsa_can_drives: node %d saved its configuration (no --nvm: kept until exit)\n",
                   bank.node(i).node_id());
    } else if (nvm->Save(bank, i, &error)) {
      std::fprintf(stderr, "vsa_can_drives: node %d saved its configuration to %s\n", bank.node(i).node_id(),
                   nvm->path().c_str());
    } else {
      std::fprintf(stderr, "vsa_can_drives: node %d: %s\n", bank.node(i).node_id(), error.c_str());
    }
  }
}

int Run(const Options& o) {
  const ConfigLoad actuator = LoadActuatorConfig(o.actuator_config);
  if (!actuator.ok) {
    std::fprintf(stderr, "vsa_can_drives: %s\n", actuator.error.c_str());
    return 2;
  }
  sim::PlantSimConfigLoad sim = sim::LoadPlantSimConfig(o.sim_config, actuator.config);
  if (!sim.ok) {
    std::fprintf(stderr, "vsa_can_drives: %s\n", sim.error.c_str());
    return 2;
  }
  if (o.small_spring) sim.config.spring.model = static_cast<int>(sim::SpringTruth::kSmallDeflection);
  const CanBusConfigLoad bus = LoadCanBusConfig(o.can_config);
  if (!bus.ok) {
    std::fprintf(stderr, "vsa_can_drives: %s\n", bus.error.c_str());
    return 2;
  }
  std::string error;
  const std::unique_ptr<sim::PlantSpring> spring = sim::MakePlantSpring(actuator.config, sim.config.spring, &error);
  if (!spring) {
    std::fprintf(stderr, "vsa_can_drives: cannot build the plant's spring: %s\n", error.c_str());
    return 2;
  }
  if (sim.config.spring.truth_seed > 0) {  // not the nominal spring the firmware's table assumes: say which
    const sim::SpringTruthPerturbation truth = sim::DrawSpringTruth(sim.config.spring, actuator.config.spring.n_leaves);
    std::fprintf(stderr, "vsa_can_drives: %s\n", sim::DescribeSpringTruth(sim.config.spring, truth).c_str());
  }
  sim::Plant plant(actuator.config, sim.config, *spring);
  sim::FaultSchedule faults;
  if (!o.faults.empty()) {
    if (!o.lockstep) {
      std::fprintf(stderr, "vsa_can_drives: --faults: only with --lockstep\n");
      return 2;
    }
    if (!sim::LoadFaultSchedule(o.faults, &faults, &error)) {
      std::fprintf(stderr, "vsa_can_drives: %s\n", error.c_str());
      return 2;
    }
  }
  PlantAdapter driven(&plant, faults);

  const std::string endpoints_path = o.drive_endpoints.empty() ? bus.drive_endpoints_path : o.drive_endpoints;
  if (endpoints_path.empty()) {
    std::fprintf(stderr, "vsa_can_drives: no drive endpoint file: give --drive-endpoints FILE or drive_endpoints in %s\n",
                 o.can_config.c_str());
    return 2;
  }
  const DriveEndpointsLoad endpoints_file = LoadDriveEndpoints(endpoints_path);
  if (!endpoints_file.ok) {
    std::fprintf(stderr, "vsa_can_drives: %s%s\n", o.drive_endpoints.empty() ? "" : "--drive-endpoints: ",
                 endpoints_file.error.c_str());
    return 2;
  }
  const EmulatedEndpoints endpoints = EmulatedEndpointsFrom(endpoints_file.endpoints);

  const double control_period_s = 1.0 / actuator.config.control.rate_hz;
  const double step_s = o.lockstep ? control_period_s : (o.tick_hz > 0.0 ? 1.0 / o.tick_hz : control_period_s);
  const DriveBankSettings settings{o.drive_settings, DriveSetupFor(actuator.config), &endpoints};
  DriveBank bank(bus.config, o.lockstep ? DriveTiming::kLockstep : DriveTiming::kRealTime, step_s, &driven, settings);
  if (!faults.empty()) bank.SetFaults(&faults);
  DriveNvm nvm(o.nvm);
  if (!nvm.Load(&bank, &error)) {
    std::fprintf(stderr, "vsa_can_drives: --nvm: %s\n", error.c_str());
    return 2;
  }
  std::uint32_t saves_seen[DriveBank::kNodes] = {0, 0, 0};

  CanSocket socket;
  const std::uint8_t nodes[3] = {static_cast<std::uint8_t>(bus.config.nodes.motor1_node_id),
                                 static_cast<std::uint8_t>(bus.config.nodes.motor2_node_id),
                                 static_cast<std::uint8_t>(bus.config.nodes.link_node_id)};
  if (!socket.Open(o.iface, nodes, 3, &error)) {
    std::fprintf(stderr, "vsa_can_drives: %s\n", error.c_str());
    return 3;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);

  std::uint64_t now_us = rt::MonotonicUs();
  const std::uint64_t end_us = o.duration_s > 0.0 ? now_us + static_cast<std::uint64_t>(o.duration_s * 1e6) : 0;
  bank.Reset(now_us);
  std::printf("ready iface=%s timing=%s step_s=%g nodes=%d,%d,%d settings=%s\n", o.iface.c_str(),
              o.lockstep ? "lockstep" : "realtime", step_s, nodes[0], nodes[1], nodes[2],
              o.drive_settings == DriveSettingsStart::kFactory ? "factory" : "configured");
  std::fflush(stdout);

  DriveFrames out;
  std::string pending;
  bool running = true;
  while (running && g_stop == 0) {
    if (!faults.empty() && faults.Active(sim::FaultKind::kDeath, bank.fault_cycle()) != nullptr) {
      std::fprintf(stderr, "vsa_can_drives: death (a scheduled fault) at cycle %lld\n",
                   static_cast<long long>(bank.fault_cycle()));
      break;  // the drives gone: no frames, ever again
    }
    if (o.lockstep) {
      // Event-driven: wake on a frame, a control line, or the next heartbeat / watchdog deadline.
      pollfd fds[2] = {{socket.fd(), POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
      const std::uint64_t deadline_us = bank.NextDeadlineUs();
      // At most a second: a bank with heartbeats off may have no deadline at all.
      const std::uint64_t wait_us = deadline_us > now_us ? std::min<std::uint64_t>(deadline_us - now_us, 1000000) : 0;
      const timespec timeout = ToTimespec(wait_us);
      ::ppoll(fds, o.control_stdin ? 2 : 1, &timeout, nullptr);
    } else {
      // Real time: sleep to the next tick (or heartbeat / estimate), like a drive's control loop.
      const timespec wake = ToTimespec(bank.NextDeadlineUs());
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr);
    }
    now_us = rt::MonotonicUs();
    CanFrame frame;
    for (;;) {
      const CanSocket::ReceiveResult r = socket.Receive(&frame);
      if (r == CanSocket::ReceiveResult::kNone || r == CanSocket::ReceiveResult::kError) break;
      if (r != CanSocket::ReceiveResult::kFrame) continue;  // error frames: nothing a drive does
      bank.OnFrame(frame, now_us, &out);
      SendAll(&socket, &out);
    }
    bank.Advance(now_us, &out);
    SendAll(&socket, &out);
    ServeSaves(bank, &nvm, saves_seen);
    if (o.control_stdin) {
      pollfd in{STDIN_FILENO, POLLIN, 0};
      if (::poll(&in, 1, 0) > 0 && (in.revents & (POLLIN | POLLHUP)) != 0) {
        running = ServeControl(&bank, socket, plant, &pending);
      }
    }
    if (end_us != 0 && now_us >= end_us) running = false;
  }
  PrintStats(bank, socket, plant);
  return 0;
}

}  // namespace
}  // namespace vsa

int main(int argc, char** argv) {
  vsa::Options options;
  std::string usage;
  std::string error;
  switch (vsa::ParseArgs(argc, argv, &options, &usage, &error)) {
    case 0:
      return vsa::Run(options);
    case 1:
      std::fputs(usage.c_str(), stdout);
      return 0;
    default:
      std::fprintf(stderr, "vsa_can_drives: %s\n%s", error.c_str(), usage.c_str());
      return 2;
  }
}
