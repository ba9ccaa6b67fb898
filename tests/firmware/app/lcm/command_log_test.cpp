// SPDX-License-Identifier: Apache-2.0
// --replay's input: commands keyed to the cycles their events name, from an LCM log.
#include "vsa/app/lcm/command_log.h"

#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "vsa/app/lcm/channels.h"
#include "vsa/app/lcm/translate.h"

namespace vsa::lcm_bridge {
namespace {

class CommandLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "command_log_test_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".lcmlog";
    std::remove(path_.c_str());
  }
  void TearDown() override { std::remove(path_.c_str()); }

  template <typename Message> void Put(lcm::LogFile& log, const char* channel, const Message& m) {
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    lcm::LogEvent e{};
    e.timestamp = ++stamp_;
    e.channel = channel;
    e.datalen = static_cast<std::int32_t>(bytes.size());
    e.data = bytes.data();
    ASSERT_EQ(log.writeEvent(&e), 0);
  }
  void Command(lcm::LogFile& log, std::uint32_t sequence, double stiffness) {
    ActuatorCommand c;
    c.sequence = sequence;
    c.mode = static_cast<std::uint8_t>(Mode::kPosition);
    c.stiffness_Nm_per_rad = stiffness;
    Put(log, kCommandChannel, ToLcm(c));
  }
  void Taken(lcm::LogFile& log, std::uint32_t sequence, std::uint64_t cycle) {
    Event e;
    e.kind = EventKind::kCommand;
    e.cycle = cycle;
    e.command_sequence = sequence;
    Put(log, kEventChannel, ToLcm(e));
  }

  std::string path_;
  std::int64_t stamp_ = 0;
};

TEST_F(CommandLogTest, CommandsComeKeyedToTheCycleTheirEventNamesInCycleOrder) {
  {
    lcm::LogFile log(path_, "w");
    ASSERT_TRUE(log.good());
    Command(log, 10, 100.0);
    Command(log, 11, 200.0);
    Command(log, 12, 300.0);  // never taken (no event): not scheduled
    Taken(log, 11, 500);      // events in another order than the commands
    Taken(log, 10, 51);
    Event faults;  // a fault event is no command's answer
    faults.kind = EventKind::kFaults;
    faults.cycle = 7;
    Put(log, kEventChannel, ToLcm(faults));
    Put(log, "VSA_TELEMETRY", vsa_lcm::telemetry_t{});  // other channels are ignored
  }
  const CommandLogLoad dut = LoadCommandLog(path_);
  ASSERT_TRUE(dut.ok) << dut.error;
  ASSERT_EQ(dut.commands.size(), 2u);
  EXPECT_EQ(dut.commands[0].cycle, 51u);
  EXPECT_EQ(dut.commands[0].command.sequence, 10u);
  EXPECT_EQ(dut.commands[0].command.stiffness_Nm_per_rad, 100.0);
  EXPECT_EQ(dut.commands[1].cycle, 500u);
  EXPECT_EQ(dut.commands[1].command.sequence, 11u);
  EXPECT_EQ(dut.unmatched, 1u);
  EXPECT_EQ(dut.undecodable, 0u);
}

TEST_F(CommandLogTest, ARepeatedSequenceIsScheduledOncePerEvent) {
  {
    lcm::LogFile log(path_, "w");
    Command(log, 5, 100.0);
    Taken(log, 5, 10);
    Taken(log, 5, 12);  // the same datagram taken twice (the firmware refused it as stale)
  }
  const CommandLogLoad dut = LoadCommandLog(path_);
  ASSERT_TRUE(dut.ok) << dut.error;
  ASSERT_EQ(dut.commands.size(), 2u);
  EXPECT_EQ(dut.commands[0].cycle, 10u);
  EXPECT_EQ(dut.commands[1].cycle, 12u);
}

TEST_F(CommandLogTest, GarbageOnTheChannelsIsCountedNotTaken) {
  {
    lcm::LogFile log(path_, "w");
    Command(log, 1, 50.0);
    Taken(log, 1, 3);
    std::uint8_t junk[5] = {1, 2, 3, 4, 5};
    lcm::LogEvent e{};
    e.timestamp = 99;
    e.channel = kCommandChannel;
    e.datalen = 5;
    e.data = junk;
    ASSERT_EQ(log.writeEvent(&e), 0);
  }
  const CommandLogLoad dut = LoadCommandLog(path_);
  ASSERT_TRUE(dut.ok) << dut.error;
  EXPECT_EQ(dut.commands.size(), 1u);
  EXPECT_EQ(dut.undecodable, 1u);
}

TEST_F(CommandLogTest, WhatCannotBeReplayedIsRefusedWithAReason) {
  CommandLogLoad dut = LoadCommandLog(path_ + ".missing");
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(dut.error.find("cannot read the log"), std::string::npos) << dut.error;
  {
    lcm::LogFile log(path_, "w");
    Command(log, 1, 50.0);  // a command nobody took
  }
  dut = LoadCommandLog(path_);
  EXPECT_FALSE(dut.ok);
  EXPECT_NE(dut.error.find("no command the firmware took"), std::string::npos) << dut.error;
}

TEST_F(CommandLogTest, ANamedActuatorReadsItsOwnChannelsOnly) {
  {
    lcm::LogFile log(path_, "w");
    ASSERT_TRUE(log.good());
    ActuatorCommand c;
    c.sequence = 20;
    c.mode = static_cast<std::uint8_t>(Mode::kPosition);
    Put(log, "knee/VSA_COMMAND", ToLcm(c));
    c.sequence = 21;
    Put(log, "hip/VSA_COMMAND", ToLcm(c));
    Event e;
    e.kind = EventKind::kCommand;
    e.cycle = 40;
    e.command_sequence = 20;
    Put(log, "knee/VSA_EVENTS", ToLcm(e));
    e.command_sequence = 21;
    Put(log, "hip/VSA_EVENTS", ToLcm(e));
  }
  const CommandLogLoad knee = LoadCommandLog(path_, "knee");
  ASSERT_TRUE(knee.ok) << knee.error;
  ASSERT_EQ(knee.commands.size(), 1u);
  EXPECT_EQ(knee.commands[0].command.sequence, 20u);
  const CommandLogLoad unnamed = LoadCommandLog(path_);
  EXPECT_FALSE(unnamed.ok);
  EXPECT_NE(unnamed.error.find("0 on VSA_COMMAND"), std::string::npos) << unnamed.error;
}

}  // namespace
}  // namespace vsa::lcm_bridge
