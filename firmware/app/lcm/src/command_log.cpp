// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/lcm/command_log.h"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>

#include <vsa_lcm/actuator_command_t.hpp>
#include <vsa_lcm/event_t.hpp>

#include "vsa/app/lcm/channels.h"
#include "vsa/app/lcm/translate.h"

namespace vsa::lcm_bridge {

CommandLogLoad LoadCommandLog(const std::string& path, const std::string& actuator) {
  const std::string command_channel = ChannelName(actuator, kCommandChannel);
  const std::string event_channel = ChannelName(actuator, kEventChannel);
  CommandLogLoad out;
  errno = 0;
  lcm::LogFile log(path, "r");
  if (!log.good()) {
    out.error = path + ": cannot read the log" + (errno != 0 ? std::string(" (") + std::strerror(errno) + ")" : "");
    return out;
  }
  std::multimap<std::uint32_t, ActuatorCommand> sent;  // by sequence
  std::vector<std::pair<std::uint64_t, std::uint32_t>> taken;  // (cycle, sequence), in log order
  std::size_t events = 0;
  for (const lcm::LogEvent* e = log.readNextEvent(); e != nullptr; e = log.readNextEvent()) {
    ++events;
    if (e->channel == command_channel) {
      vsa_lcm::actuator_command_t m;
      if (m.decode(e->data, 0, e->datalen) < 0) {
        ++out.undecodable;
        continue;
      }
      const ActuatorCommand c = FromLcm(m);
      sent.emplace(c.sequence, c);
    } else if (e->channel == event_channel) {
      vsa_lcm::event_t m;
      if (m.decode(e->data, 0, e->datalen) < 0) {
        ++out.undecodable;
        continue;
      }
      const Event ev = FromLcm(m);
      if (ev.kind == EventKind::kCommand) taken.emplace_back(ev.cycle, ev.command_sequence);
    }
  }
  if (events == 0) {
    out.error = path + ": not an LCM log, or empty";
    return out;
  }
  std::map<std::uint32_t, std::size_t> used;  // how many events of each sequence so far
  for (const auto& [cycle, sequence] : taken) {
    const auto [first, last] = sent.equal_range(sequence);
    if (first == last) continue;  // its command was not logged (a logger started late)
    // The n-th event of a sequence goes with its n-th command (or the last one logged).
    auto it = first;
    for (std::size_t n = used[sequence]++; n > 0 && std::next(it) != last; --n) ++it;
    out.commands.push_back({cycle, it->second});
  }
  std::stable_sort(out.commands.begin(), out.commands.end(),
                   [](const ScheduledCommand& a, const ScheduledCommand& b) { return a.cycle < b.cycle; });
  for (const auto& [sequence, command] : sent) {
    if (used.find(sequence) == used.end()) ++out.unmatched;
  }
  if (out.commands.empty()) {
    out.error = path + ": no command the firmware took (" + std::to_string(sent.size()) + " on " + command_channel +
                ", none with its event on " + event_channel + ")" +
                (out.undecodable > 0 ? "; " + std::to_string(out.undecodable) +
                                           " messages did not decode: a log of another version of the message types?"
                                     : "");
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace vsa::lcm_bridge
