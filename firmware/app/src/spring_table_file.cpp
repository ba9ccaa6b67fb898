// SPDX-License-Identifier: Apache-2.0
#include "vsa/app/spring_table_file.h"

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "vsa/spring/spring_table_check.h"

namespace vsa::app {

namespace {

// Explicit little-endian, byte by byte: the file reads the same on every host and board.
void PutU16(std::string& out, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffU));
}
void PutU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffU));
}
void PutU64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffU));
}
void PutF64(std::string& out, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  PutU64(out, bits);
}

std::uint64_t GetU(const std::string& in, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[at + static_cast<std::size_t>(i)])) << (8 * i);
  }
  return v;
}
double GetF64(const std::string& in, std::size_t at) {
  const std::uint64_t bits = GetU(in, at, 8);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

std::array<unsigned char, kSpringTableChecksumBytes> Sha256(const char* data, std::size_t size) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  std::array<unsigned char, kSpringTableChecksumBytes> out{};
  if (EVP_Digest(data, size, digest.data(), &length, EVP_sha256(), nullptr) == 1 &&
      length == kSpringTableChecksumBytes) {
    std::memcpy(out.data(), digest.data(), out.size());
  }
  return out;
}

std::string Hex(const unsigned char* bytes, std::size_t size) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < size; ++i) {
    out.push_back(kHex[bytes[i] >> 4]);
    out.push_back(kHex[bytes[i] & 0xf]);
  }
  return out;
}

std::size_t Doubles(std::size_t n_w, std::size_t n_X, std::size_t n_S) {
  return 2 * n_w * (n_X + 2) + (n_X + 2) + (n_S + 2);
}

constexpr const char* kRegenerate =
    "generate it again from the actuator config: vsa_table_gen --config ACTUATOR.yaml --table-out FILE";

}  // namespace

const char* SpringTableOriginName(SpringTableOrigin origin) {
  switch (origin) {
    case SpringTableOrigin::kNominal: return "nominal";
    case SpringTableOrigin::kIdentified: return "identified";
  }
  return "unknown";
}

std::string SpringTableFileBytes(const SpringTableData& d, SpringTableOrigin origin, const std::string& source,
                                 const SpringTableIdentification* identification) {
  std::string out(kSpringTableMagic, sizeof kSpringTableMagic);
  PutU32(out, identification != nullptr ? kSpringTableFileVersionIdentified : kSpringTableFileVersion);
  PutU32(out, d.format);
  PutU32(out, static_cast<std::uint32_t>(origin));
  PutU32(out, 0);
  PutU64(out, d.params_hash);
  const SpringParams& p = d.params;
  PutU32(out, static_cast<std::uint32_t>(p.n_leaves));
  PutU32(out, 0);
  for (double v : {p.E_Pa, p.b_m, p.h_m, p.L_m, p.r_m, p.sigma_allow_Pa, p.x_r_min_m, p.x_r_max_m,
                   p.lead_m_per_rev}) {
    PutF64(out, v);
  }
  PutU16(out, d.n_w);
  PutU16(out, d.n_X);
  PutU16(out, d.n_S);
  PutU16(out, 0);
  PutF64(out, d.S_top);
  std::string text = source.substr(0, kSpringTableSourceBytes - 1);
  text.resize(kSpringTableSourceBytes, '\0');
  out += text;
  if (identification != nullptr) {
    const SpringTableIdentification& id = *identification;
    PutU64(out, id.base_params_hash);
    for (double v : {id.base_E_Pa, id.base_sigma_allow_Pa, id.stiffness_factor, id.roller_offset_m, id.stress_scale,
                     id.fit_rms}) {
      PutF64(out, v);
    }
    PutU32(out, id.fit_points);
    PutU32(out, 0);
  }
  const std::size_t row = std::size_t{d.n_X} + 2;
  if (d.ratios != nullptr) {
    for (std::size_t i = 0; i < 2 * row * d.n_w; ++i) PutF64(out, d.ratios[i]);
  }
  if (d.X_per_delta_max != nullptr) {
    for (std::size_t i = 0; i < row; ++i) PutF64(out, d.X_per_delta_max[i]);
  }
  if (d.arc_ratio != nullptr) {
    for (std::size_t i = 0; i < std::size_t{d.n_S} + 2; ++i) PutF64(out, d.arc_ratio[i]);
  }
  out.append(kSpringTableChecksumBytes, '\0');
  SealSpringTableFile(&out);
  return out;
}

void SealSpringTableFile(std::string* bytes) {
  if (bytes->size() < kSpringTableHeaderBytes + kSpringTableChecksumBytes) return;
  const std::size_t body = bytes->size() - kSpringTableChecksumBytes;
  const auto digest = Sha256(bytes->data(), body);
  bytes->replace(body, kSpringTableChecksumBytes, reinterpret_cast<const char*>(digest.data()), digest.size());
}

// Fills a LoadedSpringTable (its friend), one check after the other.
struct SpringTableFileParser {
  // An identified table's correction: in range, and its parameters the base ones corrected by it.
  static std::string CheckIdentification(const LoadedSpringTable& table) {
    const SpringTableIdentification& id = table.identification_;
    const SpringParams& p = table.data_.params;
    const double c = id.stiffness_factor;
    if (!(c >= kSpringCorrectionFactorMin && c <= kSpringCorrectionFactorMax)) {
      return "identified stiffness factor " + std::to_string(c) + ": allowed " +
             std::to_string(kSpringCorrectionFactorMin) + " to " + std::to_string(kSpringCorrectionFactorMax) +
             "; calibrate again (vsa calibrate spring)";
    }
    if (!(std::fabs(id.roller_offset_m) <= kSpringCorrectionOffsetMax_m)) {
      return "identified roller offset " + std::to_string(id.roller_offset_m) + " m: allowed within +-" +
             std::to_string(kSpringCorrectionOffsetMax_m) + " m; calibrate again (vsa calibrate spring)";
    }
    const double least_scale = SpringCorrection{c, id.roller_offset_m}.StressScale();
    if (!(id.stress_scale >= least_scale * (1.0 - 1e-12)) || !std::isfinite(id.stress_scale)) {
      return "identified stress scale " + std::to_string(id.stress_scale) + ": must be at least max(c, c^(1/3)) = " +
             std::to_string(least_scale) + " (the allowed deflection would exceed the real leaves')";
    }
    const auto near = [](double a, double b) { return std::isfinite(a) && std::fabs(a - b) <= 1e-12 * std::fabs(b); };
    if (!(id.base_E_Pa > 0.0) || !near(p.E_Pa, id.base_E_Pa * c)) {
      return "identified table: its E is not the base E times the stiffness factor";
    }
    if (!(id.base_sigma_allow_Pa > 0.0) || !near(p.sigma_allow_Pa, id.base_sigma_allow_Pa * c / id.stress_scale)) {
      return "identified table: its sigma_allow is not the base one times c / stress scale";
    }
    SpringParams base = p;
    base.E_Pa = id.base_E_Pa;
    base.sigma_allow_Pa = id.base_sigma_allow_Pa;
    if (SpringParamsHash(base) != id.base_params_hash) {
      return "identified table: its base parameters' hash does not match them; calibrate again (vsa calibrate "
             "spring)";
    }
    return {};
  }

  static SpringTableFileLoad Parse(const std::string& bytes, const std::string& path, const ActuatorConfig& config) {
    SpringTableFileLoad out;
    const std::string where = "spring table " + path + ": ";
    const auto refuse = [&](const std::string& why) {
      out.error = where + why;
      return std::move(out);
    };
    const std::size_t least = kSpringTableHeaderBytes + kSpringTableChecksumBytes;
    if (bytes.size() < least) {
      return refuse("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the " +
                    std::to_string(kSpringTableHeaderBytes) + "-byte header and the " +
                    std::to_string(kSpringTableChecksumBytes) + "-byte checksum of a table file; " + kRegenerate);
    }
    if (std::memcmp(bytes.data(), kSpringTableMagic, sizeof kSpringTableMagic) != 0) {
      return refuse("not a spring table file (its first 8 bytes are not \"VSASPRNG\"): name a file that "
                    "vsa_table_gen --table-out wrote");
    }
    const std::uint64_t version = GetU(bytes, 8, 4);
    if (version != kSpringTableFileVersion && version != kSpringTableFileVersionIdentified) {
      return refuse("file version " + std::to_string(version) + ", this firmware reads versions " +
                    std::to_string(kSpringTableFileVersion) + " (nominal) and " +
                    std::to_string(kSpringTableFileVersionIdentified) + " (identified): " + kRegenerate +
                    " (with this firmware's tools)");
    }
    const bool identified_file = version == kSpringTableFileVersionIdentified;
    const std::size_t arrays_at =
        kSpringTableHeaderBytes + (identified_file ? kSpringTableIdentificationBytes : std::size_t{0});
    if (bytes.size() < arrays_at + kSpringTableChecksumBytes) {
      return refuse("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the header, the " +
                    std::to_string(kSpringTableIdentificationBytes) + "-byte identification and the checksum of a "
                    "version 2 table file; " + kRegenerate);
    }
    const std::uint64_t layout = GetU(bytes, 12, 4);
    if (layout != kSpringTableFormat) {
      return refuse("table layout " + std::to_string(layout) + ", this firmware's is " +
                    std::to_string(kSpringTableFormat) + ": " + kRegenerate + " (with this firmware's tools)");
    }
    const std::uint16_t n_w = static_cast<std::uint16_t>(GetU(bytes, 112, 2));
    const std::uint16_t n_X = static_cast<std::uint16_t>(GetU(bytes, 114, 2));
    const std::uint16_t n_S = static_cast<std::uint16_t>(GetU(bytes, 116, 2));
    if (n_w < 2 || n_w > kSpringTableMaxNW || n_X < 4 || n_X > kSpringTableMaxNX || n_S < 4 ||
        n_S > kSpringTableMaxNS) {
      return refuse("grid " + std::to_string(n_w) + " x " + std::to_string(n_X) + " (" + std::to_string(n_S) +
                    " along S): this firmware loads 2.." + std::to_string(kSpringTableMaxNW) + " nodes along w, 4.." +
                    std::to_string(kSpringTableMaxNX) + " along X and 4.." + std::to_string(kSpringTableMaxNS) +
                    " along S (vsa_table_gen --n-w, --n-x, --n-s)");
    }
    const std::size_t doubles = Doubles(n_w, n_X, n_S);
    const std::size_t expected = arrays_at + 8 * doubles + kSpringTableChecksumBytes;
    if (bytes.size() != expected) {
      return refuse(std::string(bytes.size() < expected ? "truncated" : "trailing bytes") + ": " +
                    std::to_string(bytes.size()) + " bytes, a " + std::to_string(n_w) + " x " + std::to_string(n_X) +
                    " table (" + std::to_string(n_S) + " along S) takes " + std::to_string(expected) + "; " +
                    kRegenerate);
    }
    const std::size_t body = bytes.size() - kSpringTableChecksumBytes;
    const auto digest = Sha256(bytes.data(), body);
    if (std::memcmp(digest.data(), bytes.data() + body, kSpringTableChecksumBytes) != 0) {
      return refuse("its checksum does not match its contents (sha256 " + Hex(digest.data(), digest.size()) +
                    "): the file was edited or damaged; " + kRegenerate);
    }
    const std::uint64_t origin = GetU(bytes, 16, 4);
    if (origin != static_cast<std::uint32_t>(SpringTableOrigin::kNominal) &&
        origin != static_cast<std::uint32_t>(SpringTableOrigin::kIdentified)) {
      return refuse("origin " + std::to_string(origin) + ": allowed are 1 (nominal) and 2 (identified)");
    }
    if (identified_file != (origin == static_cast<std::uint32_t>(SpringTableOrigin::kIdentified))) {
      return refuse(std::string("origin ") + (identified_file ? "nominal in a version 2 file" : "identified in a version 1 file") +
                    ": version 1 holds nominal tables, version 2 identified ones (with their correction); " +
                    kRegenerate + ", or calibrate again (vsa calibrate spring)");
    }

    auto table = std::make_unique<LoadedSpringTable>();
    table->origin_ = static_cast<SpringTableOrigin>(origin);
    const char* text = bytes.data() + 128;
    table->source_.assign(text, strnlen(text, kSpringTableSourceBytes));
    SpringTableData& d = table->data_;
    d.format = static_cast<std::uint32_t>(layout);
    d.params_hash = GetU(bytes, 24, 8);
    SpringParams& p = d.params;
    p.n_leaves = static_cast<int>(static_cast<std::int32_t>(GetU(bytes, 32, 4)));
    double* fields[] = {&p.E_Pa, &p.b_m, &p.h_m, &p.L_m, &p.r_m, &p.sigma_allow_Pa, &p.x_r_min_m, &p.x_r_max_m,
                        &p.lead_m_per_rev};
    std::size_t at = 40;
    for (double* f : fields) {
      *f = GetF64(bytes, at);
      at += 8;
    }
    d.n_w = n_w;
    d.n_X = n_X;
    d.n_S = n_S;
    d.S_top = GetF64(bytes, 120);
    if (identified_file) {
      SpringTableIdentification& id = table->identification_;
      id.base_params_hash = GetU(bytes, 256, 8);
      id.base_E_Pa = GetF64(bytes, 264);
      id.base_sigma_allow_Pa = GetF64(bytes, 272);
      id.stiffness_factor = GetF64(bytes, 280);
      id.roller_offset_m = GetF64(bytes, 288);
      id.stress_scale = GetF64(bytes, 296);
      id.fit_rms = GetF64(bytes, 304);
      id.fit_points = static_cast<std::uint32_t>(GetU(bytes, 312, 4));
    }
    at = arrays_at;
    const auto read = [&](std::vector<double>& v, std::size_t n) {
      v.resize(n);
      for (double& x : v) {
        x = GetF64(bytes, at);
        at += 8;
      }
    };
    read(table->ratios_, 2 * std::size_t{n_w} * (std::size_t{n_X} + 2));
    read(table->X_per_delta_max_, std::size_t{n_X} + 2);
    read(table->arc_ratio_, std::size_t{n_S} + 2);
    d.ratios = table->ratios_.data();
    d.X_per_delta_max = table->X_per_delta_max_.data();
    d.arc_ratio = table->arc_ratio_.data();
    d.source = table->source_.c_str();

    const ConfigError usable = CheckSpringTableData(d);
    if (!usable.ok()) {
      return refuse(std::string(usable.field) + ": " + usable.message + "; " + kRegenerate);
    }
    if (!identified_file) {
      const SpringTableCheck match = CheckSpringTableMatches(
          d, config, "generate the table for this config: vsa_table_gen --config ACTUATOR.yaml --table-out FILE");
      if (!match.ok) return refuse(match.message);
    } else {
      const std::string why = CheckIdentification(*table);
      if (!why.empty()) return refuse(why);
      // Held to the config by the nominal parameters it corrects: the config stays nominal.
      SpringTableData base = d;
      base.params.E_Pa = table->identification_.base_E_Pa;
      base.params.sigma_allow_Pa = table->identification_.base_sigma_allow_Pa;
      base.params_hash = table->identification_.base_params_hash;
      const SpringTableCheck match = CheckSpringTableMatches(
          base, config, "identify the spring with this config: vsa calibrate spring --config ACTUATOR.yaml");
      if (!match.ok) return refuse(std::string("identified table: its base (nominal) parameters: ") + match.message);
    }
    out.table = std::move(table);
    out.sha256 = Hex(Sha256(bytes.data(), bytes.size()).data(), kSpringTableChecksumBytes);
    return out;
  }
};

SpringTableFileLoad ParseSpringTableFile(const std::string& bytes, const std::string& path,
                                         const ActuatorConfig& config) {
  return SpringTableFileParser::Parse(bytes, path, config);
}

SpringTableFileLoad LoadSpringTableFile(const std::string& path, const ActuatorConfig& config) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    SpringTableFileLoad out;
    out.error = "spring table " + path + ": cannot read it (" + std::strerror(errno) +
                "): name a file that vsa_table_gen --table-out wrote";
    return out;
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) {
    SpringTableFileLoad out;
    out.error = "spring table " + path + ": read error";
    return out;
  }
  return ParseSpringTableFile(bytes.str(), path, config);
}

}  // namespace vsa::app
