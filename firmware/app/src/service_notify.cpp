// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/service_notify.h"

#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>

#if VSA_HAVE_LIBSYSTEMD
#include <systemd/sd-daemon.h>
#endif

namespace vsa::app {
namespace {

std::string Hex(std::uint32_t value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%x", value);
  return text;
}

}  // namespace

bool ServiceNotifyOptionsFromEnvironment(ServiceNotifyOptions* options, std::string* error) {
  const char* value = std::getenv("VSA_WATCHDOG_FAULTS");
  const std::string text = value != nullptr ? value : "";
  if (text.empty() || text == "link") {
    options->stop_feeding_faults = kRestartableFaults;
    return true;
  }
  if (text == "all") {
    options->stop_feeding_faults = 0xffffffffu;
    return true;
  }
  if (text == "none") {
    options->stop_feeding_faults = 0;
    return true;
  }
  char* end = nullptr;
  const unsigned long mask = std::strtoul(text.c_str(), &end, 16);
  if (text.size() > 2 && text.compare(0, 2, "0x") == 0 && end != nullptr && *end == '\0' && mask <= 0xffffffffu) {
    options->stop_feeding_faults = static_cast<std::uint32_t>(mask);
    return true;
  }
  *error = "VSA_WATCHDOG_FAULTS '" + text +
           "': allowed: link (the default: the faults a restart can mend, " + Hex(kRestartableFaults) +
           ": feedback_timeout, drive, bus, bad_feedback), all (any latched fault stops feeding the systemd "
           "watchdog), none (only a stalled loop does), or a fault mask in hex, e.g. 0x100";
  return false;
}

ServiceNotifier::ServiceNotifier(const LoopHeartbeat& heartbeat, const ServiceNotifyOptions& options)
    : heartbeat_(heartbeat), options_(options) {
#if VSA_HAVE_LIBSYSTEMD
  const char* socket = std::getenv("NOTIFY_SOCKET");
  active_ = socket != nullptr && socket[0] != '\0';
  if (active_) {
    watchdog_us_ = options_.watchdog_interval_us;
    std::uint64_t usec = 0;
    // > 0 only when $WATCHDOG_USEC is set and $WATCHDOG_PID (if set) is this process.
    if (watchdog_us_ <= 0 && sd_watchdog_enabled(0, &usec) > 0) watchdog_us_ = static_cast<std::int64_t>(usec);
  }
#endif
}

ServiceNotifier::~ServiceNotifier() { Stop(); }

bool ServiceNotifier::Supported() { return VSA_HAVE_LIBSYSTEMD != 0; }

void ServiceNotifier::Send(const std::string& state) {
#if VSA_HAVE_LIBSYSTEMD
  if (active_) sd_notify(0, state.c_str());
#else
  (void)state;
#endif
}

ServiceNotifier::Check ServiceNotifier::Tick() {
  if (!active_) return Check::kInactive;
  const std::uint64_t cycles = heartbeat_.cycles.load(std::memory_order_acquire);
  const std::uint32_t faults = heartbeat_.faults.load(std::memory_order_relaxed) & options_.stop_feeding_faults;
  const std::string at = "cycle " + std::to_string(cycles);
  if (!ready_) {
    if (cycles < options_.ready_after_cycles) return Check::kNotReady;
    ready_ = true;
    last_cycles_ = cycles;
    last_check_ = Check::kReady;
    Send("READY=1\nSTATUS=running: control loop at " + at);
    return Check::kReady;
  }
  Check check = Check::kFed;
  if (cycles == last_cycles_) {
    check = Check::kStalled;
  } else if (faults != 0) {
    check = Check::kFaulted;
  }
  last_cycles_ = cycles;
  const bool changed = check != last_check_ && !(check == Check::kFed && last_check_ == Check::kReady);
  last_check_ = check;
  std::string status;
  if (changed) {
    // Said once per change of state: in `systemctl status` and, when not fed, on stderr (the journal).
    if (check == Check::kFed) status = "STATUS=running: control loop at " + at;
    if (check == Check::kStalled) status = "STATUS=control loop stalled at " + at + ": watchdog not fed";
    if (check == Check::kFaulted) status = "STATUS=latched faults " + Hex(faults) + " at " + at + ": watchdog not fed";
    if (check != Check::kFed) std::fprintf(stderr, "vsa_firmware: %s\n", status.c_str() + 7);
  }
  if (check == Check::kFed && watchdog_us_ > 0) {
    Send(status.empty() ? "WATCHDOG=1" : "WATCHDOG=1\n" + status);
    feeds_.fetch_add(1, std::memory_order_relaxed);
  } else if (!status.empty()) {
    Send(status);
  }
  return check;
}

void ServiceNotifier::Start() {
  if (!active_ || thread_.joinable() || stopped_) return;
  started_ = true;
  Send("STATUS=starting: waiting for the control loop's first cycles");
  thread_ = std::thread([this] { Loop(); });
}

void ServiceNotifier::Loop() {
  // Signals belong to the control thread (SIGTERM stops the loop there).
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, nullptr);
  const double period_s = watchdog_us_ > 0 ? 0.5e-6 * static_cast<double>(watchdog_us_) : 0.1;
  while (!stopping_.load(std::memory_order_relaxed)) {
    Tick();
    stop_bell_.Wait(period_s);
  }
}

void ServiceNotifier::Stop() {
  if (stopped_) return;
  stopped_ = true;
  stopping_.store(true, std::memory_order_relaxed);
  stop_bell_.Ring();
  if (thread_.joinable()) thread_.join();
  if (started_) Send("STOPPING=1\nSTATUS=stopping");
}

}  // namespace vsa::app
