// SPDX-License-Identifier: Apache-2.0
// The service notifier against a real notify socket: an AF_UNIX datagram socket this test binds
// and names in $NOTIFY_SOCKET, as systemd does for a Type=notify service.
#include "vsa/app/service_notify.h"

#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "vsa/control/status.h"

namespace vsa::app {
namespace {

using Check = ServiceNotifier::Check;

class ServiceNotifyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!ServiceNotifier::Supported()) {
      GTEST_SKIP() << "built without libsystemd (VSA_HAVE_LIBSYSTEMD=0): the notifier is a no-op by design";
    }
    char dir_template[] = "/tmp/vsa_notify_XXXXXX";
    ASSERT_NE(mkdtemp(dir_template), nullptr);
    dir_ = dir_template;
    path_ = dir_ + "/notify";
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    ASSERT_GE(fd_, 0) << std::strerror(errno);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path_.c_str(), sizeof address.sun_path - 1);
    ASSERT_EQ(bind(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0) << std::strerror(errno);
    setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    setenv("WATCHDOG_USEC", "20000", 1);
    setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  }
  void TearDown() override {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    unsetenv("WATCHDOG_PID");
    if (fd_ >= 0) close(fd_);
    if (!path_.empty()) unlink(path_.c_str());
    if (!dir_.empty()) rmdir(dir_.c_str());
  }

  // Every datagram waiting now (sd_notify's sendmsg has completed when it returns: no wait needed).
  std::vector<std::string> Pending() { return Receive(0); }

  // Datagrams until `timeout_ms` passes without one.
  std::vector<std::string> Receive(int timeout_ms) {
    std::vector<std::string> got;
    std::string datagram;
    while (ReceiveOne(timeout_ms, &datagram)) got.push_back(datagram);
    return got;
  }

  bool ReceiveOne(int timeout_ms, std::string* datagram) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return false;
    char buffer[512];
    const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
    if (n <= 0) return false;
    datagram->assign(buffer, static_cast<std::size_t>(n));
    return true;
  }

  // Waits (bounded) for a datagram containing `text`; returns every datagram up to it.
  std::vector<std::string> WaitFor(const std::string& text, int timeout_ms = 5000) {
    std::vector<std::string> got;
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    std::string datagram;
    while (std::chrono::steady_clock::now() < until) {
      if (!ReceiveOne(50, &datagram)) continue;
      got.push_back(datagram);
      if (datagram.find(text) != std::string::npos) return got;
    }
    ADD_FAILURE() << "no '" << text << "' within " << timeout_ms << " ms (" << got.size() << " datagrams)";
    return got;
  }

  static int Count(const std::vector<std::string>& datagrams, const std::string& text) {
    int n = 0;
    for (const std::string& d : datagrams) n += d.find(text) != std::string::npos ? 1 : 0;
    return n;
  }

  std::string dir_;
  std::string path_;
  int fd_ = -1;
  LoopHeartbeat heartbeat_;
};

TEST_F(ServiceNotifyTest, WatchdogIntervalComesFromTheEnvironmentForThisProcessOnly) {
  EXPECT_TRUE(ServiceNotifier(heartbeat_).active());
  EXPECT_EQ(ServiceNotifier(heartbeat_).watchdog_interval_us(), 20000);
  setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);  // another process's watchdog
  EXPECT_EQ(ServiceNotifier(heartbeat_).watchdog_interval_us(), 0);
  unsetenv("NOTIFY_SOCKET");
  ServiceNotifier dut(heartbeat_);
  EXPECT_FALSE(dut.active());
  heartbeat_.Beat(100, 0);
  EXPECT_EQ(dut.Tick(), Check::kInactive);
  dut.Start();
  dut.Stop();
  EXPECT_TRUE(Pending().empty());
}

TEST_F(ServiceNotifyTest, ReadyOnlyAfterTheFirstCyclesThenFedWhileTheCountAdvances) {
  ServiceNotifyOptions options;
  options.ready_after_cycles = 10;
  ServiceNotifier dut(heartbeat_, options);
  EXPECT_EQ(dut.Tick(), Check::kNotReady);
  heartbeat_.Beat(9, 0);
  EXPECT_EQ(dut.Tick(), Check::kNotReady);
  EXPECT_TRUE(Pending().empty());
  heartbeat_.Beat(10, 0);
  EXPECT_EQ(dut.Tick(), Check::kReady);
  std::vector<std::string> got = Pending();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "READY=1\nSTATUS=running: control loop at cycle 10");
  for (std::uint64_t cycle = 11; cycle < 14; ++cycle) {
    heartbeat_.Beat(cycle, 0);
    EXPECT_EQ(dut.Tick(), Check::kFed) << "cycle " << cycle;
    got = Pending();
    ASSERT_EQ(got.size(), 1u) << "cycle " << cycle;
    EXPECT_EQ(got[0], "WATCHDOG=1");
  }
  EXPECT_EQ(dut.feeds(), 3u);
}

TEST_F(ServiceNotifyTest, AStalledLoopIsNotFedAndIsFedAgainWhenItMoves) {
  ServiceNotifyOptions options;
  options.ready_after_cycles = 1;
  ServiceNotifier dut(heartbeat_, options);
  heartbeat_.Beat(5, 0);
  ASSERT_EQ(dut.Tick(), Check::kReady);
  heartbeat_.Beat(6, 0);
  ASSERT_EQ(dut.Tick(), Check::kFed);
  Pending();
  EXPECT_EQ(dut.Tick(), Check::kStalled);  // no Beat since the last check
  std::vector<std::string> got = Pending();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "STATUS=control loop stalled at cycle 6: watchdog not fed");
  EXPECT_EQ(dut.Tick(), Check::kStalled);
  EXPECT_EQ(dut.Tick(), Check::kStalled);
  EXPECT_TRUE(Pending().empty()) << "the status is said once, and no WATCHDOG=1";
  heartbeat_.Beat(7, 0);
  EXPECT_EQ(dut.Tick(), Check::kFed);
  got = Pending();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "WATCHDOG=1\nSTATUS=running: control loop at cycle 7");
  EXPECT_EQ(dut.feeds(), 2u);
}

TEST_F(ServiceNotifyTest, ALatchedFaultStopsTheFeedingUnlessMaskedOut) {
  ServiceNotifyOptions options;
  options.ready_after_cycles = 1;
  ServiceNotifier dut(heartbeat_, options);
  heartbeat_.Beat(1, 0);
  ASSERT_EQ(dut.Tick(), Check::kReady);
  Pending();
  heartbeat_.Beat(2, kFaultFeedbackTimeout | kFaultDrive);
  EXPECT_EQ(dut.Tick(), Check::kFaulted);
  heartbeat_.Beat(3, kFaultFeedbackTimeout | kFaultDrive | kFaultDeflectionLimit);
  EXPECT_EQ(dut.Tick(), Check::kFaulted);
  std::vector<std::string> got = Pending();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "STATUS=latched faults 0x3 at cycle 2: watchdog not fed");
  EXPECT_EQ(dut.feeds(), 0u);

  options.stop_feeding_faults = kFaultConfig;  // only this one stops the feeding
  ServiceNotifier masked(heartbeat_, options);
  ASSERT_EQ(masked.Tick(), Check::kReady);
  heartbeat_.Beat(4, kFaultFeedbackTimeout | kFaultDrive);
  EXPECT_EQ(masked.Tick(), Check::kFed);
  heartbeat_.Beat(5, kFaultConfig);
  EXPECT_EQ(masked.Tick(), Check::kFaulted);
  got = Pending();
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1], "WATCHDOG=1");
  EXPECT_EQ(got[2], "STATUS=latched faults 0x100 at cycle 5: watchdog not fed");
}

TEST_F(ServiceNotifyTest, TheActuatorsOwnFaultsKeepTheFeedingByDefault) {
  // A first power-up: the encoder zeros not yet known, the deflection reads past its limit. A
  // restart would meet it again; the firmware must stay up for vsa calibrate to zero it.
  ServiceNotifyOptions options;
  options.ready_after_cycles = 1;
  ServiceNotifier dut(heartbeat_, options);
  heartbeat_.Beat(1, kFaultDeflectionLimit | kFaultLinkRange);
  ASSERT_EQ(dut.Tick(), Check::kReady);
  for (std::uint32_t fault : {kFaultDeflectionLimit, kFaultLinkRange, kFaultRollerTravel, kFaultOverspeed,
                              kFaultHoming, kFaultConfig}) {
    heartbeat_.Beat(2 + dut.feeds(), fault);
    EXPECT_EQ(dut.Tick(), Check::kFed) << "fault " << fault;
  }
  heartbeat_.Beat(20, kFaultDeflectionLimit | kFaultBus);  // the link's own: restart
  EXPECT_EQ(dut.Tick(), Check::kFaulted);
}

// Not about the socket: runs also without libsystemd.
TEST(ServiceNotifyOptionsTest, WhichFaultsStopTheFeedingComesFromTheEnvironment) {
  struct Row {
    const char* value;  // nullptr: unset
    bool ok;
    std::uint32_t mask;
  };
  const Row rows[] = {{nullptr, true, kRestartableFaults}, {"", true, kRestartableFaults},
                      {"link", true, kRestartableFaults}, {"all", true, 0xffffffffu},
                      {"none", true, 0u},           {"0x104", true, 0x104u}, {"0x0", true, 0u},
                      {"104", false, 0},            {"0x", false, 0},        {"0x1g", false, 0},
                      {"0x100000000", false, 0},    {"some", false, 0}};
  for (const Row& row : rows) {
    if (row.value == nullptr) {
      unsetenv("VSA_WATCHDOG_FAULTS");
    } else {
      setenv("VSA_WATCHDOG_FAULTS", row.value, 1);
    }
    ServiceNotifyOptions options;
    options.stop_feeding_faults = 7;
    std::string error;
    const bool ok = ServiceNotifyOptionsFromEnvironment(&options, &error);
    const std::string label = row.value == nullptr ? "(unset)" : row.value;
    EXPECT_EQ(ok, row.ok) << label;
    if (row.ok) {
      EXPECT_EQ(options.stop_feeding_faults, row.mask) << label;
    } else {
      EXPECT_EQ(options.stop_feeding_faults, 7u) << label << ": untouched when refused";
      EXPECT_NE(error.find("VSA_WATCHDOG_FAULTS '" + label + "': allowed: link"), std::string::npos) << error;
    }
  }
  unsetenv("VSA_WATCHDOG_FAULTS");
}

// The helper thread as the firmware runs it: a "loop" thread beats, the notifier says READY and
// feeds; the loop stalls, the feeding stops; Stop says STOPPING. Bounded waits only.
TEST_F(ServiceNotifyTest, TheHelperThreadFeedsALiveLoopAndStopsFeedingAStalledOne) {
  std::atomic<bool> beating{true};
  std::atomic<bool> paused{false};
  std::atomic<bool> done{false};
  std::thread loop([&] {
    std::uint64_t cycle = 0;
    while (!done.load()) {
      if (beating.load()) {
        paused.store(false);
        heartbeat_.Beat(++cycle, 0);
      } else {
        paused.store(true);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  ServiceNotifier dut(heartbeat_);
  ASSERT_EQ(dut.watchdog_interval_us(), 20000);
  dut.Start();
  std::vector<std::string> all = WaitFor("READY=1");
  EXPECT_EQ(Count(all, "READY=1"), 1);
  EXPECT_EQ(Count(all, "WATCHDOG=1"), 0) << "never fed before ready";
  for (int i = 0; i < 3; ++i) {
    const std::vector<std::string> got = WaitFor("WATCHDOG=1");
    all.insert(all.end(), got.begin(), got.end());
  }
  beating.store(false);
  for (int i = 0; i < 500 && !paused.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(paused.load());
  // The beat before the pause may be fed once; after it every check (each 10 ms: half of
  // WATCHDOG_USEC) finds the count standing and must not feed.
  const std::uint64_t feeds_at_pause = dut.feeds();
  std::vector<std::string> got = Receive(300);
  EXPECT_LE(Count(got, "WATCHDOG=1"), 1);
  all.insert(all.end(), got.begin(), got.end());
  const std::uint64_t feeds_stalled = dut.feeds();
  EXPECT_LE(feeds_stalled - feeds_at_pause, 1u);
  got = Receive(300);
  EXPECT_EQ(Count(got, "WATCHDOG=1"), 0) << "a stalled loop was fed";
  EXPECT_EQ(dut.feeds(), feeds_stalled);
  EXPECT_GE(Count(all, "STATUS=control loop stalled"), 1);
  beating.store(true);
  got = WaitFor("WATCHDOG=1");
  EXPECT_EQ(Count(got, "STATUS=running"), 1) << "the status says it runs again";
  dut.Stop();
  got = Pending();
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back(), "STOPPING=1\nSTATUS=stopping");
  done.store(true);
  loop.join();
}

}  // namespace
}  // namespace vsa::app
