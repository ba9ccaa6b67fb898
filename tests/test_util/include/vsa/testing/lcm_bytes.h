// SPDX-License-Identifier: Apache-2.0
#pragma once

// Helpers for the LCM translator tests: a message through its wire bytes, and bit-exact doubles.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace vsa::testing {

/// Encodes and decodes `message`: what arrives is what the other side decodes.
template <typename Message> Message ThroughBytes(const Message& message) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(message.getEncodedSize()));
  EXPECT_EQ(message.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  Message decoded{};
  EXPECT_EQ(decoded.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  return decoded;
}

/// Same bits (NaN payloads and signed zeros included).
inline bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace vsa::testing
