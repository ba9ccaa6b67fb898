// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: one arbitrary CAN frame through every CAN Simple decoder (vsa::can_codec).
// Input: 4 bytes id (little endian, flags included), 1 byte length (any, as a broken driver might
// report), 8 bytes data. Invariants: a decoder accepts only a standard data frame of its command
// id and DBC length, leaves the output untouched otherwise, and what it accepts re-encodes to a
// frame that decodes to the same message (floats bit for bit, NaN payloads included).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_input.h"
#include "vsa/can/odrive_codec.h"

namespace {

using namespace vsa;
using namespace vsa::odrive;

template <typename M>
void Check(const CanFrame& frame) {
  M decoded;
  std::memset(static_cast<void*>(&decoded), 0xA5, sizeof decoded);
  M untouched;
  std::memcpy(static_cast<void*>(&untouched), &decoded, sizeof decoded);
  const DecodeStatus status = Decode(frame, &decoded);
  VSA_FUZZ_CHECK(DecodeStatusName(status) != nullptr);
  if (status != DecodeStatus::kOk) {
    VSA_FUZZ_CHECK(std::memcmp(&decoded, &untouched, sizeof decoded) == 0);
    return;
  }
  VSA_FUZZ_CHECK((frame.id & (kCanEffFlag | kCanErrFlag | kCanRtrFlag)) == 0);
  VSA_FUZZ_CHECK(CmdOf(frame.id) == static_cast<std::uint8_t>(M::kCmd));
  VSA_FUZZ_CHECK(frame.len == M::kLen);
  const CanFrame again = Encode(NodeOf(frame.id), decoded);
  VSA_FUZZ_CHECK(again.id == (frame.id & kCanSffMask));
  VSA_FUZZ_CHECK(again.len == M::kLen);
  M round_trip;
  std::memcpy(static_cast<void*>(&round_trip), &untouched, sizeof round_trip);
  VSA_FUZZ_CHECK(Decode(again, &round_trip) == DecodeStatus::kOk);
  // The structs are plain fields; compare what Pack writes (padding is not part of the message).
  CanFrame a, b;
  decoded.Pack(a.data);
  round_trip.Pack(b.data);
  VSA_FUZZ_CHECK(std::memcmp(a.data, b.data, sizeof a.data) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vsa::fuzz::Input in(data, size);
  CanFrame frame;
  frame.id = in.U32();
  frame.len = in.U8();
  in.Bytes(frame.data, sizeof frame.data);
  Check<Heartbeat>(frame);
  Check<ErrorStatus>(frame);
  Check<EncoderEstimates>(frame);
  Check<Torques>(frame);
  Check<Version>(frame);
  Check<SetAxisState>(frame);
  Check<SetControllerMode>(frame);
  Check<SetInputTorque>(frame);
  Check<SetLimits>(frame);
  Check<SetInputPos>(frame);
  Check<SetPosGain>(frame);
  Check<SetVelGains>(frame);
  Check<ClearErrors>(frame);
  Check<Estop>(frame);
  for (std::uint8_t cmd = 0; cmd <= kCmdMask; ++cmd) {
    const bool request = IsRequest(frame, static_cast<Cmd>(cmd));
    VSA_FUZZ_CHECK(!request || ((frame.id & kCanRtrFlag) != 0 && CmdOf(frame.id) == cmd));
    VSA_FUZZ_CHECK(CmdName(cmd) != nullptr);
  }
  VSA_FUZZ_CHECK(FirstErrorName(frame.id) != nullptr);
  VSA_FUZZ_CHECK(AxisStateName(frame.data[0]) != nullptr);
  return 0;
}
