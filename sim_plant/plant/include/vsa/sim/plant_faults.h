// SPDX-License-Identifier: Apache-2.0
#pragma once

// Faults on purpose, keyed to the control cycle: a schedule (what goes wrong, from which cycle to
// which) and the plant-level fault model both plant front ends apply (the LCM server and the CAN
// drive bank): a stuck or noisy encoder, corrupted or delayed readings, a stalled sensor clock, a
// jammed ball screw, an impact on the link. Transport faults (death, silence, dropped answers,
// axis errors, refused closed loop, bus-off) are each front end's, read from the same schedule.
// Seeded randomness only: a schedule and a seed give the same faults on every run.

#include <array>
#include <cstdint>
#include <string>

#include "vsa/sim/gaussian_noise.h"
#include "vsa/sim/plant.h"
#include "vsa/sim/plant_io.h"

namespace vsa::sim {

/// What goes wrong. The text names (FaultKindName) are the scenario files' and the schedule's.
enum class FaultKind : std::uint8_t {
  kDeath,             ///< the front end stops for good: no answers, no frames (a dead plant or bus)
  kSilent,            ///< the target answers nothing (a drive unplugged), then comes back
  kDrop,              ///< value % of the cycles' answers / estimate frames lost (seeded)
  kDelay,             ///< readings value cycles old
  kCorrupt,           ///< value % of the cycles' readings carry a NaN in the target's position
  kClockStall,        ///< the readings' timestamp stops advancing (the shafts still move)
  kStuckEncoder,      ///< the target's reading frozen at its value when the fault began
  kNoisyEncoder,      ///< Gaussian noise of value rad std added to the target's position
  kJam,               ///< the ball screw seized: motor 2's shaft held where it was
  kImpact,            ///< value N m on the link for the window
  kAxisError,         ///< the target drive raises axis error bits value (once, at the start)
  kRefuseClosedLoop,  ///< the target drive refuses closed loop (a persistent error value) for the window
  kBusOff,            ///< the bus is gone for the window (every node silent, bus error), then back
  kLeafBreak,         ///< value leaves (a whole number >= 1) carry nothing from its start (for the window)
};
inline constexpr int kFaultKinds = 14;

/// The kind's name ("death", "stuck_encoder", ...); "?" out of range.
const char* FaultKindName(FaultKind kind);

/// Which shaft or drive: motor1, motor2, link (the order of Feedback::drive_error), or all.
inline constexpr int kFaultTargetAll = -1;

/// One scheduled fault: active on cycles [from_cycle, until_cycle); until_cycle 0: to the end.
struct FaultEvent {
  FaultKind kind = FaultKind::kDeath;
  std::int64_t from_cycle = 0;
  std::int64_t until_cycle = 0;
  int target = kFaultTargetAll;
  double value = 0.0;

  bool ActiveAt(std::int64_t cycle) const {
    return cycle >= from_cycle && (until_cycle == 0 || cycle < until_cycle);
  }
  bool Hits(int index) const { return target == kFaultTargetAll || target == index; }
};

/// The faults of one run, in a fixed array (no allocation after parsing).
class FaultSchedule {
 public:
  static constexpr int kMaxEvents = 32;

  /// False when full.
  bool Add(const FaultEvent& event);
  int size() const { return size_; }
  const FaultEvent& event(int i) const { return events_[static_cast<std::size_t>(i)]; }
  /// The first event of `kind` active at `cycle` that hits shaft/drive `index` (-1: any), or null.
  const FaultEvent* Active(FaultKind kind, std::int64_t cycle, int index = kFaultTargetAll) const;
  bool empty() const { return size_ == 0; }

  std::uint64_t seed = 1;  ///< for drop, corrupt and noise

 private:
  std::array<FaultEvent, kMaxEvents> events_{};
  int size_ = 0;
};

/// Parses the schedule's text: `#` comments, one `seed N` line at most, and one fault a line,
/// `KIND FROM_CYCLE UNTIL_CYCLE TARGET VALUE` (TARGET all|motor1|motor2|link; UNTIL 0: to the
/// end). False with `error` ("line 3: ...: allowed ...") on anything else.
bool ParseFaultSchedule(const std::string& text, FaultSchedule* out, std::string* error);

/// Reads and parses a schedule file; the error names the file.
bool LoadFaultSchedule(const std::string& path, FaultSchedule* out, std::string* error);

/// A seeded coin for cycle `cycle`: true with probability percent / 100, the same for the same
/// (seed, salt, cycle) whatever else was asked before (a repeat of a cycle gets the same answer).
bool FaultChance(std::uint64_t seed, std::uint64_t salt, std::int64_t cycle, double percent);

/// The plant-level fault model: what the schedule does to the plant before a cycle's step
/// (jam, impact) and to its readings after it (delay, stuck, noisy, corrupt, clock stall).
/// Without faults both are the identity. No allocation.
class PlantFaults {
 public:
  static constexpr int kMaxDelayCycles = 64;

  explicit PlantFaults(const FaultSchedule& schedule);

  /// Before the plant steps cycle `cycle`: sets its disturbance (jam, impact).
  void BeforeStep(std::int64_t cycle, Plant* plant) const;
  /// The readings of cycle `cycle` as the faults make them; call once per cycle, in order.
  SensorReadings Apply(std::int64_t cycle, const SensorReadings& truth);

 private:
  const FaultSchedule& schedule_;
  GaussianNoise noise_;
  std::array<SensorReadings, kMaxDelayCycles + 1> ring_{};
  std::int64_t recorded_ = 0;  // readings recorded so far
  std::array<ShaftReading, 3> stuck_{};
  std::array<bool, 3> stuck_held_{false, false, false};
  std::uint64_t stalled_utime_us_ = 0;
  bool stall_held_ = false;
};

}  // namespace vsa::sim
