// SPDX-License-Identifier: Apache-2.0
#pragma once

// The spring table as a file (docs/design.md, The spring table as data): what vsa_table_gen
// --table-out writes on the host and vsa_firmware --spring-table loads on the board, so that a
// config with other leaves (or, later, an identified spring) runs without another firmware build.
//
// Binary, little-endian, fixed layout: the doubles are stored as their IEEE-754 bits, so the loaded
// table is bit for bit the one the generator made (the compiled-in table's values, exactly, for the
// same config), and the loader parses it without a number reader or an allocation per value.
//
//   offset  size  field
//        0     8  magic "VSASPRNG"
//        8     4  u32 file version (kSpringTableFileVersion)
//       12     4  u32 SpringTableData layout (kSpringTableFormat)
//       16     4  u32 origin: 1 nominal (tabulated from a config's spring section), 2 identified
//       20     4  u32 reserved, 0
//       24     8  u64 SpringParamsHash of the parameters below
//       32     8  u32 n_leaves, u32 reserved 0
//       40    72  f64 E, b, h, L, r, sigma_allow, x_r_min, x_r_max, lead (SpringParams order)
//      112     8  u16 n_w, n_X, n_S (grid sizes without ghosts), u16 reserved 0
//      120     8  f64 S_top (the S^2 grid is [0, S_top^2]; w is [0, 1], X [x_r_min^2, x_r_max^2])
//      128   128  where the table came from (the config file's name, an identification's), NUL padded
//      256     *  f64 ratios[2 n_w (n_X + 2)], X_per_delta_max[n_X + 2], arc_ratio[n_S + 2]
//      end    32  SHA-256 of every byte before it
//
// File version 2 (an identified table, origin 2; vsa calibrate spring, docs/calibration-spring.md)
// has the same 256-byte header, where the parameters are the corrected ones (E scaled by the fitted
// stiffness factor c, sigma_allow by c / max(c, c^(1/3))), then 64 bytes of identification before
// the arrays (which start at 320):
//      256     8  u64 SpringParamsHash of the base (nominal) parameters it corrects: the config's
//      264    16  f64 base E, base sigma_allow (the other base parameters are those above)
//      280    24  f64 stiffness factor c, roller offset o [m], stress scale max(c, c^(1/3))
//      304     8  f64 the fit's RMS residual, relative to the largest measured torque
//      312     8  u32 points the fit used, u32 reserved 0
// Version 1 files are nominal tables (origin 1) and are read as before.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vsa/config/actuator_config.h"
#include "vsa/spring/spring_correction.h"
#include "vsa/spring/spring_table.h"

namespace vsa::app {

inline constexpr char kSpringTableMagic[8] = {'V', 'S', 'A', 'S', 'P', 'R', 'N', 'G'};
inline constexpr std::uint32_t kSpringTableFileVersion = 1;            ///< nominal tables
inline constexpr std::uint32_t kSpringTableFileVersionIdentified = 2;  ///< identified tables
inline constexpr std::size_t kSpringTableIdentificationBytes = 64;
inline constexpr std::size_t kSpringTableHeaderBytes = 256;
inline constexpr std::size_t kSpringTableChecksumBytes = 32;
inline constexpr std::size_t kSpringTableSourceBytes = 128;
/// The largest grids the firmware loads (nodes without ghosts): about 4.3 MiB at most, allocated
/// once at start. The default grid is 129 x 17 (+ 33 along S).
inline constexpr std::uint16_t kSpringTableMaxNW = 1025;
inline constexpr std::uint16_t kSpringTableMaxNX = 257;
inline constexpr std::uint16_t kSpringTableMaxNS = 1025;

/// Where a table came from: nominal (tabulated from a config's spring section) or identified (the
/// nominal spring corrected by a fit on the actuator, vsa calibrate spring; checked against the
/// config by the base parameters it corrects).
enum class SpringTableOrigin : std::uint32_t { kNominal = 1, kIdentified = 2 };
const char* SpringTableOriginName(SpringTableOrigin origin);

/// What an identified table records of its fit (file version 2).
struct SpringTableIdentification {
  std::uint64_t base_params_hash = 0;  ///< SpringParamsHash of the nominal parameters corrected
  double base_E_Pa = 0.0;              ///< the nominal E and sigma_allow (the rest as the table's)
  double base_sigma_allow_Pa = 0.0;
  double stiffness_factor = 1.0;       ///< c: T = c T_nominal(delta, x_r + o)
  double roller_offset_m = 0.0;        ///< o
  double stress_scale = 1.0;           ///< max(c, c^(1/3))
  double fit_rms = 0.0;                ///< the fit's RMS residual over the largest measured |T|
  std::uint32_t fit_points = 0;        ///< points the fit used
};

/// The file's bytes for `data`, checksum included. `source` is cut to 127 characters. Identified
/// (`identification` given): file version 2 with the identification; else version 1. No checks:
/// the generator checks what it builds (tests write broken tables with it).
std::string SpringTableFileBytes(const SpringTableData& data, SpringTableOrigin origin, const std::string& source,
                                 const SpringTableIdentification* identification = nullptr);
/// Rewrites the checksum of `bytes` (at least the header and checksum long) over the rest.
void SealSpringTableFile(std::string* bytes);

/// A table loaded from a file: owns its arrays (allocated once, at load); data() is what
/// SpringTable reads. Neither copied nor moved, so data()'s pointers stay valid for its lifetime.
class LoadedSpringTable {
 public:
  LoadedSpringTable() = default;
  LoadedSpringTable(const LoadedSpringTable&) = delete;
  LoadedSpringTable& operator=(const LoadedSpringTable&) = delete;

  const SpringTableData& data() const { return data_; }
  SpringTableOrigin origin() const { return origin_; }
  /// Identified tables: their fit (zeros and factor 1 for a nominal table).
  const SpringTableIdentification& identification() const { return identification_; }
  /// The hash held to the config's spring section: the base parameters' for an identified table.
  std::uint64_t checked_params_hash() const {
    return origin_ == SpringTableOrigin::kIdentified ? identification_.base_params_hash : data_.params_hash;
  }

 private:
  friend struct SpringTableFileParser;
  std::string source_;
  std::vector<double> ratios_;
  std::vector<double> X_per_delta_max_;
  std::vector<double> arc_ratio_;
  SpringTableOrigin origin_ = SpringTableOrigin::kNominal;
  SpringTableIdentification identification_;
  SpringTableData data_;
};

struct SpringTableFileLoad {
  std::unique_ptr<LoadedSpringTable> table;  ///< null when refused
  std::string sha256;                        ///< of the file's bytes, when loaded
  std::string error;                         ///< "spring table FILE: what is wrong: what is allowed"
};

/// Reads and checks the file, in this order: its size against the header, the magic, the file
/// version and the table layout, the grid sizes (within the maxima above), the size those give, the
/// checksum, the origin (nominal in version 1, identified in version 2), CheckSpringTableData
/// (finite values, k falling with x_r, delta_max growing, the hash of its own parameters), an
/// identified table's correction (c, o, the stress scale in range; its parameters the base ones
/// corrected; the base hash that of the base parameters), and last CheckSpringTableMatches against
/// `config`'s spring section (an identified table's base parameters). Any failure refuses the
/// whole table.
SpringTableFileLoad LoadSpringTableFile(const std::string& path, const ActuatorConfig& config);
/// The same on bytes already read; `path` names the file in messages.
SpringTableFileLoad ParseSpringTableFile(const std::string& bytes, const std::string& path,
                                         const ActuatorConfig& config);

}  // namespace vsa::app
