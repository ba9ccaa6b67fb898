// SPDX-License-Identifier: Apache-2.0
// The spring table file (vsa/app/spring_table_file.h): a good file loads bit for bit as the
// compiled-in table; every bad one is refused, with the file and the reason named.
#include "vsa/app/spring_table_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>
#include <vector>

#include "vsa/config_yaml/config_file.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/table_gen/spring_table_builder.h"

namespace vsa::app {
namespace {

constexpr const char* kPath = "board/spring_table.bin";

class SpringTableFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ConfigLoad load = LoadActuatorConfig(std::string(VSA_SOURCE_DIR) + "/config/default_actuator.yaml");
    ASSERT_TRUE(load.ok) << load.error;
    config_ = load.config;
    // What vsa_table_gen --table-out writes for the default config: the one builder, then the file.
    build_ = BuildSpringTable(SpringParamsFromConfig(config_), "default_actuator.yaml");
    ASSERT_TRUE(build_.table) << build_.error;
    bytes_ = SpringTableFileBytes(build_.table->data(), SpringTableOrigin::kNominal, "default_actuator.yaml");
  }

  SpringTableFileLoad Parse(const std::string& bytes) const { return ParseSpringTableFile(bytes, kPath, config_); }

  // Refused, naming the file and containing `why`.
  void ExpectRefused(const std::string& bytes, const std::string& why) const {
    const SpringTableFileLoad load = Parse(bytes);
    EXPECT_EQ(load.table, nullptr);
    EXPECT_EQ(load.error.rfind(std::string("spring table ") + kPath + ": ", 0), 0u) << load.error;
    EXPECT_NE(load.error.find(why), std::string::npos) << load.error;
  }

  ActuatorConfig config_;
  SpringTableBuild build_;
  std::string bytes_;
};

TEST_F(SpringTableFileTest, AGoodFileLoadsAsTheCompiledInTableExactly) {
  const SpringTableFileLoad load = Parse(bytes_);
  ASSERT_NE(load.table, nullptr) << load.error;
  EXPECT_EQ(load.error, "");
  EXPECT_EQ(load.sha256.size(), 64u);
  const SpringTableData& got = load.table->data();
  const SpringTableData& built_in = DefaultSpringTableData();
  EXPECT_EQ(load.table->origin(), SpringTableOrigin::kNominal);
  EXPECT_STREQ(got.source, "default_actuator.yaml");
  EXPECT_EQ(got.format, built_in.format);
  EXPECT_EQ(got.params_hash, built_in.params_hash);
  EXPECT_EQ(std::memcmp(&got.params.E_Pa, &built_in.params.E_Pa, sizeof(double)), 0);
  EXPECT_EQ(got.params.n_leaves, built_in.params.n_leaves);
  ASSERT_EQ(got.n_w, built_in.n_w);
  ASSERT_EQ(got.n_X, built_in.n_X);
  ASSERT_EQ(got.n_S, built_in.n_S);
  EXPECT_EQ(std::memcmp(&got.S_top, &built_in.S_top, sizeof(double)), 0);
  const std::size_t row = std::size_t{got.n_X} + 2;
  EXPECT_EQ(std::memcmp(got.ratios, built_in.ratios, 2 * row * got.n_w * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(got.X_per_delta_max, built_in.X_per_delta_max, row * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(got.arc_ratio, built_in.arc_ratio, (std::size_t{got.n_S} + 2) * sizeof(double)), 0);
  // And so the model answers the same, to the bit.
  const SpringTable from_file(got);
  const SpringTable compiled_in(built_in);
  ASSERT_TRUE(from_file.usable());
  for (const double x_r : {0.015, 0.0231, 0.035, 0.0549}) {
    for (const double u : {0.0, 0.3, -0.7, 0.99}) {
      const double delta = u * compiled_in.DeltaMax(x_r);
      const SpringState a = from_file.Evaluate(delta, x_r);
      const SpringState b = compiled_in.Evaluate(delta, x_r);
      EXPECT_EQ(a.valid, b.valid);
      EXPECT_EQ(a.tau_Nm, b.tau_Nm);
      EXPECT_EQ(a.k_Nm_per_rad, b.k_Nm_per_rad);
      EXPECT_EQ(from_file.InverseStiffness(b.k_Nm_per_rad, delta).x_r_m,
                compiled_in.InverseStiffness(b.k_Nm_per_rad, delta).x_r_m);
    }
  }
}

TEST_F(SpringTableFileTest, LoadsFromDiskAndNamesAMissingFile) {
  char dir[] = "/tmp/vsa-table-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/spring_table.bin";
  {
    std::ofstream out(path, std::ios::binary);
    out << bytes_;
  }
  const SpringTableFileLoad load = LoadSpringTableFile(path, config_);
  EXPECT_NE(load.table, nullptr) << load.error;
  const SpringTableFileLoad missing = LoadSpringTableFile(path + ".absent", config_);
  EXPECT_EQ(missing.table, nullptr);
  EXPECT_NE(missing.error.find(path + ".absent: cannot read it"), std::string::npos) << missing.error;
  std::remove(path.c_str());
  rmdir(dir);
}

TEST_F(SpringTableFileTest, RefusesATruncatedFile) {
  ExpectRefused(bytes_.substr(0, bytes_.size() - 1000), "truncated: ");
  ExpectRefused(bytes_.substr(0, bytes_.size() - 1000), "table (33 along S) takes " + std::to_string(bytes_.size()));
  ExpectRefused(bytes_.substr(0, 100), "truncated: 100 bytes, shorter than the 256-byte header");
  ExpectRefused("", "truncated: 0 bytes");
  ExpectRefused(bytes_ + "x", "trailing bytes");
}

TEST_F(SpringTableFileTest, RefusesABadMagic) {
  std::string bytes = bytes_;
  bytes[0] = 'X';
  ExpectRefused(bytes, "not a spring table file");
}

TEST_F(SpringTableFileTest, RefusesAnotherVersionOrLayout) {
  std::string bytes = bytes_;
  bytes[8] = 3;
  ExpectRefused(bytes, "file version 3, this firmware reads versions 1 (nominal) and 2 (identified)");
  bytes = bytes_;
  bytes[12] = 9;
  ExpectRefused(bytes, "table layout 9");
}

TEST_F(SpringTableFileTest, RefusesABadChecksum) {
  std::string bytes = bytes_;
  bytes[kSpringTableHeaderBytes + 800] = static_cast<char>(bytes[kSpringTableHeaderBytes + 800] ^ 0x01);  // a ratio's bit
  ExpectRefused(bytes, "its checksum does not match its contents");
  bytes = bytes_;
  bytes.back() = static_cast<char>(bytes.back() ^ 0x40);  // the checksum itself
  ExpectRefused(bytes, "its checksum does not match its contents");
}

TEST_F(SpringTableFileTest, RefusesATableOfOtherSpringParameters) {
  SpringParams thicker = SpringParamsFromConfig(config_);
  thicker.h_m = 0.00105;
  const SpringTableBuild other = BuildSpringTable(thicker, "thick_leaves.yaml");
  ASSERT_TRUE(other.table) << other.error;
  const std::string bytes = SpringTableFileBytes(other.table->data(), SpringTableOrigin::kNominal, "thick_leaves.yaml");
  ExpectRefused(bytes, "config's spring parameters (hash 0x");
  ExpectRefused(bytes, "generated from thick_leaves.yaml; first difference: spring.thickness_m");
  ExpectRefused(bytes, "vsa_table_gen --config ACTUATOR.yaml --table-out FILE");
  // ... which the config it was made from runs.
  ActuatorConfig thick = config_;
  thick.spring.thickness_m = 0.00105;
  EXPECT_NE(ParseSpringTableFile(bytes, kPath, thick).table, nullptr);
}

TEST_F(SpringTableFileTest, RefusesAHashThatIsNotItsParameters) {
  std::string bytes = bytes_;
  bytes[24] = static_cast<char>(bytes[24] ^ 0x01);
  SealSpringTableFile(&bytes);
  ExpectRefused(bytes, "spring_table.params_hash: table hash does not match its own parameters");
}

TEST_F(SpringTableFileTest, RefusesNonMonotonicStiffness) {
  const SpringTableData& good = build_.table->data();
  const std::size_t row = std::size_t{good.n_X} + 2;
  std::vector<double> ratios(good.ratios, good.ratios + 2 * row * good.n_w);
  // k_ratio of the w node 5 at X node 8 (stored at 9): 50 times its value, so k rises there.
  ratios[5 * 2 * row + 2 * 9 + 1] *= 50.0;
  SpringTableData bad = good;
  bad.ratios = ratios.data();
  ExpectRefused(SpringTableFileBytes(bad, SpringTableOrigin::kNominal, "x.yaml"),
                "spring_table.stiffness: table stiffness must be positive and fall monotonically with x_r");
  ratios[5 * 2 * row + 2 * 9 + 1] = -1.0;
  ExpectRefused(SpringTableFileBytes(bad, SpringTableOrigin::kNominal, "x.yaml"), "spring_table.stiffness");
}

TEST_F(SpringTableFileTest, RefusesValuesThatAreNotNumbers) {
  const SpringTableData& good = build_.table->data();
  std::vector<double> arc(good.arc_ratio, good.arc_ratio + good.n_S + 2);
  arc[3] = std::numeric_limits<double>::quiet_NaN();
  SpringTableData bad = good;
  bad.arc_ratio = arc.data();
  ExpectRefused(SpringTableFileBytes(bad, SpringTableOrigin::kNominal, "x.yaml"), "spring_table.values");
}

TEST_F(SpringTableFileTest, RefusesAnOversizedGrid) {
  std::string bytes = bytes_;
  bytes[112] = static_cast<char>(2000 & 0xff);  // n_w = 2000
  bytes[113] = static_cast<char>(2000 >> 8);
  SealSpringTableFile(&bytes);
  ExpectRefused(bytes, "grid 2000 x 17 (33 along S): this firmware loads 2..1025 nodes along w, 4..257 along X");
  bytes = bytes_;
  bytes[114] = 3;  // n_X = 3
  bytes[115] = 0;
  SealSpringTableFile(&bytes);
  ExpectRefused(bytes, "grid 129 x 3");
}

TEST_F(SpringTableFileTest, RefusesAnUnknownOrigin) {
  std::string bytes = bytes_;
  bytes[16] = 7;
  SealSpringTableFile(&bytes);
  ExpectRefused(bytes, "origin 7: allowed are 1 (nominal) and 2 (identified)");
}

// ---------------------------------------------------------------- identified tables (file version 2)
class IdentifiedSpringTableTest : public SpringTableFileTest {
 protected:
  static constexpr double kFactor = 1.08;
  static constexpr double kOffset_m = -0.0003;

  void SetUp() override {
    SpringTableFileTest::SetUp();
    nominal_ = SpringParamsFromConfig(config_);
    identified_ = BuildIdentifiedSpringTable(nominal_, {kFactor, kOffset_m}, "fit c 1.08 on default_actuator.yaml");
    ASSERT_TRUE(identified_.table) << identified_.error;
    id_ = Identification({kFactor, kOffset_m});
    id_bytes_ = SpringTableFileBytes(identified_.table->data(), SpringTableOrigin::kIdentified,
                                     "fit c 1.08 on default_actuator.yaml", &id_);
  }

  SpringTableIdentification Identification(const SpringCorrection& c) const {
    SpringTableIdentification id;
    id.base_params_hash = SpringParamsHash(nominal_);
    id.base_E_Pa = nominal_.E_Pa;
    id.base_sigma_allow_Pa = nominal_.sigma_allow_Pa;
    id.stiffness_factor = c.stiffness_factor;
    id.roller_offset_m = c.roller_offset_m;
    id.stress_scale = c.StressScale();
    id.fit_rms = 0.002;
    id.fit_points = 28;
    return id;
  }

  SpringParams nominal_;
  SpringTableBuild identified_;
  SpringTableIdentification id_;
  std::string id_bytes_;
};

TEST_F(IdentifiedSpringTableTest, TheIdentityCorrectionIsTheNominalTableBitForBit) {
  const SpringTableBuild same = BuildIdentifiedSpringTable(nominal_, SpringCorrection{}, "default_actuator.yaml");
  ASSERT_TRUE(same.table) << same.error;
  const std::string a = SpringTableFileBytes(same.table->data(), SpringTableOrigin::kNominal, "default_actuator.yaml");
  EXPECT_EQ(a, bytes_);
}

TEST_F(IdentifiedSpringTableTest, LoadsCheckedByItsBaseParametersAndAnswersTheCorrectedSpring) {
  EXPECT_EQ(id_bytes_.size(), bytes_.size() + kSpringTableIdentificationBytes);
  EXPECT_EQ(id_bytes_[8], 2);  // file version 2
  const SpringTableFileLoad load = Parse(id_bytes_);
  ASSERT_NE(load.table, nullptr) << load.error;
  EXPECT_EQ(load.table->origin(), SpringTableOrigin::kIdentified);
  EXPECT_EQ(load.table->checked_params_hash(), SpringParamsHash(nominal_));  // the config's: it stays nominal
  EXPECT_NE(load.table->data().params_hash, SpringParamsHash(nominal_));
  EXPECT_DOUBLE_EQ(load.table->data().params.E_Pa, kFactor * nominal_.E_Pa);
  EXPECT_EQ(load.table->identification().stiffness_factor, kFactor);
  EXPECT_EQ(load.table->identification().roller_offset_m, kOffset_m);
  EXPECT_EQ(load.table->identification().fit_points, 28u);
  EXPECT_STREQ(load.table->data().source, "fit c 1.08 on default_actuator.yaml");
  // T and k are the corrected spring's, c T_nominal(delta, x_r + o); the allowed deflection is
  // where the stiffer leaves (E c: stress x c) reach sigma_allow, never beyond the nominal's there.
  const SpringTable identified(load.table->data());
  const SpringTable nominal(DefaultSpringTableData());
  ASSERT_TRUE(identified.usable());
  for (const double x_r : {0.016, 0.0231, 0.035, 0.0549}) {
    EXPECT_LE(identified.DeltaMax(x_r), nominal.DeltaMax(x_r + kOffset_m));
    EXPECT_GT(identified.DeltaMax(x_r), 0.8 * nominal.DeltaMax(x_r + kOffset_m));
    for (const double u : {0.0, 0.3, -0.7, 0.95}) {
      const double delta = u * identified.DeltaMax(x_r);
      const SpringState a = identified.Evaluate(delta, x_r);
      const SpringState b = nominal.Evaluate(delta, x_r + kOffset_m);
      ASSERT_TRUE(a.valid && b.valid) << x_r << " " << delta;
      // Within 0.05 %: the offset's factor (x_r / (x_r + o))^3 is interpolated along X too
      // (Catmull-Rom on 17 nodes), 3e-4 at the stiff end; the nominal table is good to 1e-7.
      EXPECT_NEAR(a.k_Nm_per_rad, kFactor * b.k_Nm_per_rad, 5e-4 * a.k_Nm_per_rad) << x_r << " " << delta;
      if (delta != 0.0) {
        EXPECT_NEAR(a.tau_Nm, kFactor * b.tau_Nm, 5e-4 * std::fabs(a.tau_Nm)) << x_r << " " << delta;
      }
    }
  }
}

TEST_F(IdentifiedSpringTableTest, SofterLeavesAreTakenAsThinnerForTheStressLimit) {
  const SpringCorrection softer{0.8, 0.0};
  EXPECT_DOUBLE_EQ(softer.StressScale(), std::cbrt(0.8));  // thinner leaves: stress x c^(1/3) > x c
  const SpringTableBuild build = BuildIdentifiedSpringTable(nominal_, softer, "softer");
  ASSERT_TRUE(build.table) << build.error;
  const SpringTable soft(build.table->data());
  const SpringTable nominal(DefaultSpringTableData());
  for (const double x_r : {0.016, 0.035, 0.0549}) {
    // The nominal stress per deflection times c^(1/3) reaches sigma_allow later than nominal, by
    // about c^(-1/3) in the force: never as late as c (E only) would say.
    EXPECT_GT(soft.DeltaMax(x_r), nominal.DeltaMax(x_r));
    EXPECT_LT(soft.DeltaMax(x_r), nominal.DeltaMax(x_r) / 0.8);
  }
}

TEST_F(IdentifiedSpringTableTest, RefusesAnIdentificationThatDoesNotHold) {
  // Another config's base parameters: the identified table corrects a spring this config is not.
  ActuatorConfig thick = config_;
  thick.spring.thickness_m = 0.00105;
  const SpringTableFileLoad other = ParseSpringTableFile(id_bytes_, kPath, thick);
  EXPECT_EQ(other.table, nullptr);
  EXPECT_NE(other.error.find("identified table: its base (nominal) parameters: config's spring parameters (hash"),
            std::string::npos) << other.error;
  EXPECT_NE(other.error.find("first difference: spring.thickness_m"), std::string::npos) << other.error;
  // An identified origin in a version 1 file, a nominal one in a version 2 file.
  std::string bytes = id_bytes_;
  bytes[8] = 1;
  SealSpringTableFile(&bytes);
  ExpectRefused(bytes, "trailing bytes");
  bytes = SpringTableFileBytes(identified_.table->data(), SpringTableOrigin::kIdentified, "x");
  ExpectRefused(bytes, "origin identified in a version 1 file");
  bytes = SpringTableFileBytes(identified_.table->data(), SpringTableOrigin::kNominal, "x", &id_);
  ExpectRefused(bytes, "origin nominal in a version 2 file");
  // A base hash that is not the base parameters'.
  SpringTableIdentification id = id_;
  id.base_params_hash ^= 1;
  ExpectRefused(SpringTableFileBytes(identified_.table->data(), SpringTableOrigin::kIdentified, "x", &id),
                "its base parameters' hash does not match them");
  // Parameters that are not the base ones corrected.
  id = id_;
  id.stiffness_factor = 1.07;
  ExpectRefused(SpringTableFileBytes(identified_.table->data(), SpringTableOrigin::kIdentified, "x", &id),
                "its E is not the base E times the stiffness factor");
  id = id_;
  id.stress_scale = 1.0;
  ExpectRefused(SpringTableFileBytes(identified_.table->data(), SpringTableOrigin::kIdentified, "x", &id),
                "identified stress scale 1.000000: must be at least max(c, c^(1/3)) = 1.080000");
  id = id_;
  id.stiffness_factor = 2.5;
  ExpectRefused(SpringTableFileBytes(identified_.table->data(), SpringTableOrigin::kIdentified, "x", &id),
                "identified stiffness factor 2.500000: allowed 0.500000 to 2.000000");
  id = id_;
  id.roller_offset_m = 0.003;
  ExpectRefused(SpringTableFileBytes(identified_.table->data(), SpringTableOrigin::kIdentified, "x", &id),
                "identified roller offset 0.003000 m: allowed within +-0.002000 m");
  // A changed byte of the identification: the checksum.
  bytes = id_bytes_;
  bytes[290] = static_cast<char>(bytes[290] ^ 0x01);
  ExpectRefused(bytes, "its checksum does not match its contents");
}

TEST_F(IdentifiedSpringTableTest, TheGeneratorRefusesAnImplausibleCorrection) {
  const SpringTableBuild big = BuildIdentifiedSpringTable(nominal_, {3.0, 0.0}, "x");
  EXPECT_EQ(big.table, nullptr);
  EXPECT_NE(big.error.find("stiffness factor 3.000000: allowed 0.500000 to 2.000000"), std::string::npos) << big.error;
  const SpringTableBuild far = BuildIdentifiedSpringTable(nominal_, {1.0, 0.0025}, "x");
  EXPECT_EQ(far.table, nullptr);
  EXPECT_NE(far.error.find("roller offset 0.002500 m: allowed within +-0.002000 m"), std::string::npos) << far.error;
}

}  // namespace
}  // namespace vsa::app
