// SPDX-License-Identifier: Apache-2.0
// The identity message's translator: every field from where it comes, the health line.
#include "vsa/app/lcm/identity.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "vsa/control/status.h"

namespace vsa::lcm_bridge {
namespace {

IdentityInfo Info() {
  IdentityInfo info;
  info.actuator = "knee";
  info.version = "v1.2-3-gabcdef0-dirty";
  info.git_commit = std::string(40, 'a');
  info.build_type = "Release";
  info.target = "aarch64-linux-gnu";
  info.hal = "can";
  info.spring_table_hash = HexHash64(0x0123456789abcdefull);
  info.spring_table_source = "file /etc/vsa/spring_table.bin (nominal, from knee.yaml, sha256 00)";
  info.config_hash = std::string(64, 'b');
  info.can_config_hash = std::string(64, 'c');
  return info;
}

TEST(IdentityTest, EveryFieldComesThrough) {
  IdentityLive live;
  live.uptime_us = 12'345'678;
  live.cycles = 4321;
  live.mode = Mode::kTorque;
  live.faults = 0;
  live.overruns = 7;
  live.lateness_max_s = 0.00025;
  live.running = true;
  const vsa_lcm::identity_t m = ToLcm(Info(), live, 1'700'000'000'000'000);
  EXPECT_EQ(m.utime, 1'700'000'000'000'000);
  EXPECT_EQ(m.actuator, "knee");
  EXPECT_EQ(m.version, "v1.2-3-gabcdef0-dirty");
  EXPECT_EQ(m.git_commit, std::string(40, 'a'));
  EXPECT_EQ(m.build_type, "Release");
  EXPECT_EQ(m.target, "aarch64-linux-gnu");
  EXPECT_EQ(m.hal, "can");
  EXPECT_EQ(m.spring_table_hash, "0x0123456789abcdef");
  EXPECT_EQ(m.spring_table_source, "file /etc/vsa/spring_table.bin (nominal, from knee.yaml, sha256 00)");
  EXPECT_EQ(m.config_hash, std::string(64, 'b'));
  EXPECT_EQ(m.can_config_hash, std::string(64, 'c'));
  EXPECT_EQ(m.uptime_us, 12'345'678);
  EXPECT_EQ(m.cycles, 4321);
  EXPECT_EQ(m.mode, static_cast<std::int32_t>(Mode::kTorque));
  EXPECT_EQ(m.faults, 0);
  EXPECT_EQ(m.overruns, 7);
  EXPECT_DOUBLE_EQ(m.lateness_max_ms, 0.25);
  EXPECT_TRUE(m.healthy);
  EXPECT_EQ(m.health, "ok");
  // It encodes (the decoding side is Python's: vsa ctl identity, the integration test).
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
}

TEST(IdentityTest, ALatchedFaultIsUnhealthyAndNamed) {
  IdentityLive live;
  live.running = true;
  live.cycles = 10;
  live.faults = kFaultFeedbackTimeout | kFaultBus;
  const vsa_lcm::identity_t m = ToLcm(Info(), live, 0);
  EXPECT_FALSE(m.healthy);
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%x", live.faults);
  EXPECT_EQ(m.health, std::string("faults ") + hex + " (feedback_timeout, bus)");
}

TEST(IdentityTest, AStalledOrUnstartedLoopIsUnhealthy) {
  IdentityLive live;
  EXPECT_EQ(HealthLine(live), "loop not running yet (no cycle)");
  EXPECT_FALSE(ToLcm(Info(), live, 0).healthy);
  live.cycles = 500;
  live.since_sample_s = 2.04;
  EXPECT_EQ(HealthLine(live), "loop stalled: no sample for 2.0 s (at cycle 500)");
  live.faults = kFaultDrive;
  EXPECT_NE(HealthLine(live).find("; faults 0x"), std::string::npos) << HealthLine(live);
}

TEST(IdentityTest, TableHashIsSixteenHexDigits) {
  EXPECT_EQ(HexHash64(0), "0x0000000000000000");
  EXPECT_EQ(HexHash64(~0ull), "0xffffffffffffffff");
}

}  // namespace
}  // namespace vsa::lcm_bridge
