// SPDX-License-Identifier: Apache-2.0
// The identity's fixed facts: the build info generated from git, SHA-256 of the files.
#include "vsa/app/identity_source.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

namespace vsa::app {
namespace {

std::string TempFile(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

bool IsHex(const std::string& text) { return text.find_first_not_of("0123456789abcdef") == std::string::npos; }

TEST(BuildInfoTest, EveryFieldIsFilledIn) {
  const BuildInfo build = GetBuildInfo();
  EXPECT_GT(std::strlen(build.version), 0u);
  EXPECT_GT(std::strlen(build.build_type), 0u);
  EXPECT_GT(std::strlen(build.target), 0u);
  const std::string commit = build.git_commit;
  EXPECT_TRUE(commit == "unknown" || (commit.size() == 40 && IsHex(commit))) << commit;
  // The target names the machine it was built for, e.g. x86_64-linux-gnu or aarch64-linux-gnu.
  EXPECT_NE(std::string(build.target).find('-'), std::string::npos) << build.target;
}

TEST(FileHashTest, Sha256OfKnownBytes) {
  std::string hex, error;
  ASSERT_TRUE(Sha256FileHex(TempFile("abc.txt", "abc"), &hex, &error)) << error;  // FIPS 180-2 example
  EXPECT_EQ(hex, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  ASSERT_TRUE(Sha256FileHex(TempFile("empty.txt", ""), &hex, &error)) << error;
  EXPECT_EQ(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // Longer than one read buffer.
  ASSERT_TRUE(Sha256FileHex(TempFile("a_million.txt", std::string(1'000'000, 'a')), &hex, &error)) << error;
  EXPECT_EQ(hex, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(FileHashTest, AMissingFileIsNamed) {
  std::string hex, error;
  EXPECT_FALSE(Sha256FileHex("/nonexistent/actuator.yaml", &hex, &error));
  EXPECT_NE(error.find("/nonexistent/actuator.yaml"), std::string::npos) << error;
}

TEST(IdentityInfoTest, GathersBuildHashesAndHal) {
  IdentitySources sources;
  sources.actuator = "knee";
  sources.hal = "sim";
  sources.config_path = TempFile("actuator.yaml", "abc");
  sources.table_hash = 0xfeedull;
  sources.table_source = "compiled-in (from default_actuator.yaml)";
  lcm_bridge::IdentityInfo info;
  std::string error;
  ASSERT_TRUE(MakeIdentityInfo(sources, &info, &error)) << error;
  EXPECT_EQ(info.actuator, "knee");
  EXPECT_EQ(info.hal, "sim");
  EXPECT_EQ(info.version, GetBuildInfo().version);
  EXPECT_EQ(info.spring_table_hash, "0x000000000000feed");
  EXPECT_EQ(info.spring_table_source, "compiled-in (from default_actuator.yaml)");
  EXPECT_EQ(info.config_hash, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(info.can_config_hash, "");
  sources.can_config_path = "/nonexistent/can_bus.yaml";
  EXPECT_FALSE(MakeIdentityInfo(sources, &info, &error));
  EXPECT_NE(error.find("/nonexistent/can_bus.yaml"), std::string::npos) << error;
}

}  // namespace
}  // namespace vsa::app
