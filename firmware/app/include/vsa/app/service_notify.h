// SPDX-License-Identifier: Apache-2.0
#pragma once

// The firmware as a systemd service (Type=notify, WatchdogSec=): READY=1 once the HAL is up and
// the loop runs, WATCHDOG=1 while the loop is healthy, STATUS= lines, STOPPING=1 on the way out.
// Uses libsystemd's sd_notify where the build found it (VSA_HAVE_LIBSYSTEMD=1) and does nothing
// elsewhere, or when the process was not started by systemd (no $NOTIFY_SOCKET).

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "vsa/app/loop_heartbeat.h"
#include "vsa/control/status.h"
#include "vsa/rt/doorbell.h"

namespace vsa::app {

/// The faults a restart of the process can mend: the link to the drives or the plant (no fresh
/// feedback, a drive's error, the bus, bad feedback). The others are the actuator's own state
/// (a deflection or a link angle past its limit, the roller outside its travel, an overspeed, a
/// homing that met no stop, a refused config): a restart meets them again at its first cycle, and
/// a restart loop ends at systemd's start limit with no firmware left for `vsa calibrate` or
/// `vsa ctl clear` to reach. At a first power-up the encoder zeros are not known yet and the
/// deflection reads past its limit: exactly the case that needs the firmware running.
constexpr std::uint32_t kRestartableFaults = kFaultFeedbackTimeout | kFaultDrive | kFaultBus | kFaultBadFeedback;

struct ServiceNotifyOptions {
  /// READY=1 once the loop has run this many cycles (the HAL's first answers came in).
  std::uint64_t ready_after_cycles = 10;
  /// Latched faults (FaultBit) that stop the watchdog feeding: a faulted loop is restarted by
  /// systemd (the controller comes back disabled: nothing moves until an operator enables it).
  std::uint32_t stop_feeding_faults = kRestartableFaults;
  /// The watchdog interval; 0: from the environment systemd gives ($WATCHDOG_USEC, $WATCHDOG_PID).
  std::int64_t watchdog_interval_us = 0;
};

/// Reads $VSA_WATCHDOG_FAULTS into `options->stop_feeding_faults`: unset or "link"
/// (kRestartableFaults), "all" (any latched fault stops the feeding), "none" (only a stalled loop
/// does), or a FaultBit mask ("0x104").
/// False, with `error` naming the value and what is allowed, on anything else.
bool ServiceNotifyOptionsFromEnvironment(ServiceNotifyOptions* options, std::string* error);

/// Watches a LoopHeartbeat and speaks systemd's notify protocol for it.
class ServiceNotifier {
 public:
  /// What one health check found (and so sent).
  enum class Check {
    kInactive,  ///< not a notify service (no $NOTIFY_SOCKET) or built without libsystemd: nothing sent
    kNotReady,  ///< the loop has not run ready_after_cycles yet: nothing sent
    kReady,     ///< READY=1 sent (with a STATUS line)
    kFed,       ///< the cycle count advanced, no stopping fault: WATCHDOG=1 sent
    kStalled,   ///< the cycle count did not advance since the last check: not fed
    kFaulted,   ///< a stopping fault is latched: not fed
  };

  explicit ServiceNotifier(const LoopHeartbeat& heartbeat, const ServiceNotifyOptions& options = {});
  ~ServiceNotifier();
  ServiceNotifier(const ServiceNotifier&) = delete;
  ServiceNotifier& operator=(const ServiceNotifier&) = delete;

  /// True when the build has libsystemd's sd_notify.
  static bool Supported();
  /// True when Supported() and systemd gave a notify socket.
  bool active() const { return active_; }
  /// The watchdog interval systemd asked for (0: none); the helper checks at half of it.
  std::int64_t watchdog_interval_us() const { return watchdog_us_; }

  /// One health check, sending what it found (see Check). Called by the helper thread; tests call
  /// it directly.
  Check Tick();

  /// Starts the helper thread (nothing when inactive): Tick() every half watchdog interval
  /// (100 ms without a watchdog, until ready).
  void Start();
  /// Stops the helper thread, then STOPPING=1 (when started). Idempotent; the destructor calls it.
  void Stop();

  std::uint64_t feeds() const { return feeds_.load(std::memory_order_relaxed); }

 private:
  void Loop();
  void Send(const std::string& state);

  const LoopHeartbeat& heartbeat_;
  const ServiceNotifyOptions options_;
  bool active_ = false;
  std::int64_t watchdog_us_ = 0;
  bool ready_ = false;
  std::uint64_t last_cycles_ = 0;
  Check last_check_ = Check::kNotReady;
  bool started_ = false;
  bool stopped_ = false;
  std::atomic<std::uint64_t> feeds_{0};
  std::atomic<bool> stopping_{false};
  rt::Doorbell stop_bell_;
  std::thread thread_;
};

}  // namespace vsa::app
