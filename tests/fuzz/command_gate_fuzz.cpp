// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the operator link's command path as the firmware runs it, message by
// message: actuator_command_t decode -> the signed-command gate (vsa::app::CommandGate, with or
// without a key) -> lcm_bridge::FromLcm -> Controller::Submit on a controller fed rest feedback,
// then a few control cycles.
//
// Input: one flags byte, then messages, each a length byte, that many bytes, and a byte of
// cycles to run after it (0-15). Flags: bit 0 the gate has a key; bit 1 the harness signs every
// decodable message with that key (so the fuzzer reaches the window and sequence checks); bit 2
// it also stamps them with the gate's wall clock; bit 3 it flips one bit of each signed message
// (the bit chosen by the message's first byte).
//
// Invariants: with a key nothing passes the gate unless its tag is the key's tag of the message
// (a bit-flipped signed message never passes; the fuzzer knows valid tags only from the seeds
// signed with the harness's key), and accepted sequences strictly increase; without
// a key exactly the whole-buffer decodes pass; the controller's motor command is always finite,
// and zero when the drives are disabled.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <numbers>

#include "fuzz_input.h"
#include "vsa/app/command_auth.h"
#include "vsa/app/lcm/translate.h"
#include "vsa/config/actuator_config.h"
#include "vsa/control/controller.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/spring_table.h"

namespace {

using namespace vsa;
using app::CommandGate;
using app::CommandGateOptions;
using lcm_bridge::LinkRefusal;
using vsa_lcm::actuator_command_t;

constexpr std::int64_t kStartWallUs = 1'800'000'000'000'000;
constexpr int kEncodedMax = 256;

app::CommandKey FuzzKey() {
  app::CommandKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(0xC0 + i);
  return key;
}

// The actuator at rest: motor 1 and the link at 0, the rollers mid-travel (as the unit tests'
// FeedbackSource); each cycle's feedback carries a fresh time stamp.
struct Rig {
  ActuatorConfig config;
  SpringTable spring{DefaultSpringTableData()};
  Feedback rest;

  Rig() {
    const double x_r_m = 0.035;
    rest.motor2.position_rad =
        (x_r_m - config.ball_screw.home_offset_m) * 2.0 * std::numbers::pi / config.ball_screw.lead_m_per_rev;
  }
};

const Feedback& Next(Feedback* feedback) {
  feedback->utime += 1000;
  return *feedback;
}

Rig& TheRig() {
  static Rig rig;
  return rig;
}

// Built once (the gain schedule's designs are costly) and copied for each input, so every input
// starts from the same controller.
const Controller& Prototype() {
  static const Controller prototype = [] {
    Controller c(TheRig().config, TheRig().spring);
    VSA_FUZZ_CHECK(c.config_ok());
    for (int i = 0; i < 10; ++i) c.Update(Next(&TheRig().rest), 0.001);
    return c;
  }();
  return prototype;
}

void CheckMotorCommand(const MotorCommand& m) {
  VSA_FUZZ_CHECK(std::isfinite(m.motor1_torque_Nm) && std::isfinite(m.motor2_torque_Nm));
  VSA_FUZZ_CHECK(m.enable || (m.motor1_torque_Nm == 0.0 && m.motor2_torque_Nm == 0.0));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Controller controller(Prototype());
  Feedback feedback = TheRig().rest;  // the prototype's last feedback: time goes on from there
  vsa::fuzz::Input in(data, size);
  const std::uint8_t flags = in.U8();
  CommandGateOptions options;
  options.have_key = (flags & 1u) != 0;
  options.key = FuzzKey();
  options.start_wall_us = kStartWallUs;
  CommandGate gate(options);
  const bool sign = options.have_key && (flags & 2u) != 0;

  std::int64_t now_wall_us = kStartWallUs + 1'000'000;
  std::uint64_t now_us = 0;
  bool have_sequence = false;
  std::uint32_t last_sequence = 0;
  const int encoded_size = actuator_command_t{}.getEncodedSize();

  while (!in.empty()) {
    std::uint8_t buffer[kEncodedMax];
    std::size_t length = in.Bytes(buffer, in.U8());
    const int cycles = in.U8() & 15;
    now_wall_us += 1000;
    now_us += 1000;

    bool flipped = false;
    if (sign) {
      actuator_command_t m{};
      if (m.decode(buffer, 0, static_cast<int>(length)) == static_cast<int>(length)) {
        if ((flags & 4u) != 0) m.utime = now_wall_us;
        app::SignCommand(&m, options.key);
        length = static_cast<std::size_t>(m.encode(buffer, 0, kEncodedMax));
        if ((flags & 8u) != 0 && length > 0) {
          const std::size_t bit = buffer[0] % (length * 8);
          buffer[bit / 8] = static_cast<std::uint8_t>(buffer[bit / 8] ^ (1u << (bit % 8)));
          flipped = true;
        }
      }
    }

    actuator_command_t message{};
    const LinkRefusal why = gate.Check(buffer, length, now_wall_us, &message);
    if (why == LinkRefusal::kNone) {
      VSA_FUZZ_CHECK(length == static_cast<std::size_t>(encoded_size));
      if (options.have_key) {
        VSA_FUZZ_CHECK(!flipped);
        const app::CommandTag want = app::ComputeCommandTag(message, options.key);
        VSA_FUZZ_CHECK(std::equal(want.begin(), want.end(), std::begin(message.tag)));
        VSA_FUZZ_CHECK(!std::all_of(want.begin(), want.end(), [](std::uint8_t b) { return b == 0; }));
        VSA_FUZZ_CHECK(message.sequence >= 0 && message.sequence <= 0xFFFFFFFFll);
        const auto sequence = static_cast<std::uint32_t>(message.sequence);
        VSA_FUZZ_CHECK(!have_sequence || static_cast<std::int32_t>(sequence - last_sequence) > 0);
        have_sequence = true;
        last_sequence = sequence;
        VSA_FUZZ_CHECK(message.utime >= options.start_wall_us);
        VSA_FUZZ_CHECK(std::llabs(message.utime - now_wall_us) <= options.window_us);
      }
      const ActuatorCommand command = lcm_bridge::FromLcm(message);
      const CommandReason reason = controller.Submit(command, now_us);
      VSA_FUZZ_CHECK(CommandReasonName(reason) != nullptr);
      VSA_FUZZ_CHECK(controller.status().last_command_reason == reason);
    } else {
      VSA_FUZZ_CHECK(static_cast<int>(why) < lcm_bridge::kLinkRefusalCount);
      VSA_FUZZ_CHECK(options.have_key || why == LinkRefusal::kUndecodable);
    }
    for (int i = 0; i < cycles; ++i) CheckMotorCommand(controller.Update(Next(&feedback), 0.001));
  }
  CheckMotorCommand(controller.Update(Next(&feedback), 0.001));
  return 0;
}
