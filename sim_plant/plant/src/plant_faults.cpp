// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant_faults.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace vsa::sim {
namespace {

constexpr const char* kKindNames[kFaultKinds] = {
    "death", "silent", "drop", "delay", "corrupt", "clock_stall", "stuck_encoder",
    "noisy_encoder", "jam", "impact", "axis_error", "refuse_closed_loop", "bus_off", "leaf_break"};
constexpr const char* kTargetNames = "all, motor1, motor2, link";

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

bool ParseTarget(const std::string& word, int* target) {
  static const char* const kNames[] = {"motor1", "motor2", "link"};
  if (word == "all") {
    *target = kFaultTargetAll;
    return true;
  }
  for (int i = 0; i < 3; ++i) {
    if (word == kNames[i]) {
      *target = i;
      return true;
    }
  }
  return false;
}

bool ParseInt(const std::string& word, std::int64_t* out) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(word.c_str(), &end, 10);
  if (word.empty() || *end != '\0' || errno != 0 || v < 0) return false;
  *out = v;
  return true;
}

ShaftReading* Shaft(SensorReadings* r, int index) {
  return index == 0 ? &r->motor1 : index == 1 ? &r->motor2 : &r->link;
}

}  // namespace

const char* FaultKindName(FaultKind kind) {
  const auto i = static_cast<int>(kind);
  return i >= 0 && i < kFaultKinds ? kKindNames[i] : "?";
}

bool FaultSchedule::Add(const FaultEvent& event) {
  if (size_ >= kMaxEvents) return false;
  events_[static_cast<std::size_t>(size_++)] = event;
  return true;
}

const FaultEvent* FaultSchedule::Active(FaultKind kind, std::int64_t cycle, int index) const {
  for (int i = 0; i < size_; ++i) {
    const FaultEvent& e = events_[static_cast<std::size_t>(i)];
    if (e.kind == kind && e.ActiveAt(cycle) && (index == kFaultTargetAll || e.Hits(index))) return &e;
  }
  return nullptr;
}

bool ParseFaultSchedule(const std::string& text, FaultSchedule* out, std::string* error) {
  *out = FaultSchedule{};
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  bool have_seed = false;
  while (std::getline(lines, line)) {
    ++number;
    const std::string where = "line " + std::to_string(number) + ": ";
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string kind_word;
    if (!(words >> kind_word)) continue;
    if (kind_word == "seed") {
      std::string value, extra;
      std::int64_t seed = 0;
      if (have_seed || !(words >> value) || !ParseInt(value, &seed) || (words >> extra)) {
        *error = where + "seed: one line 'seed N' with a whole number N >= 0";
        return false;
      }
      out->seed = static_cast<std::uint64_t>(seed);
      have_seed = true;
      continue;
    }
    FaultEvent e;
    int kind = -1;
    for (int i = 0; i < kFaultKinds; ++i) {
      if (kind_word == kKindNames[i]) kind = i;
    }
    if (kind < 0) {
      std::string allowed;
      for (const char* name : kKindNames) allowed += (allowed.empty() ? "" : ", ") + std::string(name);
      *error = where + "unknown fault kind '" + kind_word + "' (allowed: " + allowed + ")";
      return false;
    }
    e.kind = static_cast<FaultKind>(kind);
    std::string from, until, target, value, extra;
    if (!(words >> from >> until >> target >> value) || (words >> extra)) {
      *error = where + kind_word + ": want KIND FROM_CYCLE UNTIL_CYCLE TARGET VALUE";
      return false;
    }
    if (!ParseInt(from, &e.from_cycle) || !ParseInt(until, &e.until_cycle) ||
        (e.until_cycle != 0 && e.until_cycle <= e.from_cycle)) {
      *error = where + kind_word + ": cycles must be whole numbers >= 0, UNTIL after FROM (or 0: to the end)";
      return false;
    }
    if (!ParseTarget(target, &e.target)) {
      *error = where + kind_word + ": unknown target '" + target + "' (allowed: " + kTargetNames + ")";
      return false;
    }
    char* end = nullptr;
    e.value = std::strtod(value.c_str(), &end);
    if (*end != '\0' || !std::isfinite(e.value)) {
      *error = where + kind_word + ": value must be a finite number, got '" + value + "'";
      return false;
    }
    if (e.kind == FaultKind::kDelay && !(e.value >= 0 && e.value <= PlantFaults::kMaxDelayCycles)) {
      *error = where + "delay: value is cycles, 0.." + std::to_string(PlantFaults::kMaxDelayCycles);
      return false;
    }
    if (e.kind == FaultKind::kLeafBreak && !(e.value >= 1.0 && e.value == std::floor(e.value))) {
      *error = where + "leaf_break: value is the leaves broken, a whole number >= 1 (at most spring.n_leaves)";
      return false;
    }
    if (!out->Add(e)) {
      *error = where + "at most " + std::to_string(FaultSchedule::kMaxEvents) + " faults";
      return false;
    }
  }
  return true;
}

bool LoadFaultSchedule(const std::string& path, FaultSchedule* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot read the fault schedule";
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();
  if (!ParseFaultSchedule(text.str(), out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

bool FaultChance(std::uint64_t seed, std::uint64_t salt, std::int64_t cycle, double percent) {
  if (!(percent > 0.0)) return false;
  const std::uint64_t bits = SplitMix64(SplitMix64(seed ^ (salt * 0x632BE59BD9B4E019ull)) ^ static_cast<std::uint64_t>(cycle));
  const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;  // [0, 1)
  return u * 100.0 < percent;
}

PlantFaults::PlantFaults(const FaultSchedule& schedule) : schedule_(schedule), noise_(schedule.seed) {}

void PlantFaults::BeforeStep(std::int64_t cycle, Plant* plant) const {
  if (schedule_.empty()) return;
  PlantDisturbance d;
  for (int i = 0; i < schedule_.size(); ++i) {
    const FaultEvent& e = schedule_.event(i);
    if (!e.ActiveAt(cycle)) continue;
    if (e.kind == FaultKind::kImpact) d.link_torque_Nm += e.value;
    if (e.kind == FaultKind::kJam) d.screw_jammed = true;
    if (e.kind == FaultKind::kLeafBreak) d.broken_leaves += static_cast<int>(e.value);
  }
  plant->SetDisturbance(d);
}

SensorReadings PlantFaults::Apply(std::int64_t cycle, const SensorReadings& truth) {
  if (schedule_.empty()) return truth;
  constexpr int kRing = kMaxDelayCycles + 1;
  ring_[static_cast<std::size_t>(recorded_ % kRing)] = truth;
  ++recorded_;
  SensorReadings r = truth;
  if (const FaultEvent* e = schedule_.Active(FaultKind::kDelay, cycle)) {
    const auto back = std::min<std::int64_t>(static_cast<std::int64_t>(e->value), recorded_ - 1);
    r = ring_[static_cast<std::size_t>((recorded_ - 1 - back) % kRing)];
  }
  for (int i = 0; i < 3; ++i) {
    ShaftReading* shaft = Shaft(&r, i);
    if (schedule_.Active(FaultKind::kStuckEncoder, cycle, i) != nullptr) {
      if (!stuck_held_[static_cast<std::size_t>(i)]) stuck_[static_cast<std::size_t>(i)] = *shaft;
      stuck_held_[static_cast<std::size_t>(i)] = true;
      *shaft = stuck_[static_cast<std::size_t>(i)];
    } else {
      stuck_held_[static_cast<std::size_t>(i)] = false;
    }
    if (const FaultEvent* e = schedule_.Active(FaultKind::kNoisyEncoder, cycle, i)) {
      shaft->position_rad += e->value * noise_.Next();
    }
    if (const FaultEvent* e = schedule_.Active(FaultKind::kCorrupt, cycle, i)) {
      if (FaultChance(schedule_.seed, 100u + static_cast<std::uint64_t>(i), cycle, e->value)) {
        shaft->position_rad = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  if (schedule_.Active(FaultKind::kClockStall, cycle) != nullptr) {
    if (!stall_held_) stalled_utime_us_ = r.utime_us;
    stall_held_ = true;
    r.utime_us = stalled_utime_us_;
  } else {
    stall_held_ = false;
  }
  return r;
}

}  // namespace vsa::sim
