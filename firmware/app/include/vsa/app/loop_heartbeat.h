// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <atomic>
#include <cstdint>

namespace vsa::app {

/// The control loop's sign of life, for a watcher on another thread (the service watchdog): the
/// loop stores its cycle count and latched faults after every cycle (two relaxed/release stores,
/// lock-free, no allocation); the watcher sees the count advance or not.
struct LoopHeartbeat {
  std::atomic<std::uint64_t> cycles{0};
  std::atomic<std::uint32_t> faults{0};  ///< the controller's latched FaultBits as of `cycles`

  void Beat(std::uint64_t cycle_count, std::uint32_t latched_faults) noexcept {
    faults.store(latched_faults, std::memory_order_relaxed);
    cycles.store(cycle_count, std::memory_order_release);
  }
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "the heartbeat must be lock-free");

}  // namespace vsa::app
