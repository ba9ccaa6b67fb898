// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vsa/spring/spring_correction.h"
#include "vsa/spring/spring_table.h"

namespace vsa {

/// Grid sizes of a spring table, in nodes without the ghosts. The defaults give about 1e-7
/// relative error in T and k over the default actuator's envelope in about 40 KiB.
struct SpringTableGrid {
  int n_w = 129;  ///< along w = (|delta| / delta_max)^2, interpolated linearly
  int n_X = 17;   ///< along X = x_r^2, Catmull-Rom
  int n_S = 33;   ///< along S^2 for the arc length
};

class SpringTableStorage;

/// The parameters an identified table carries: E scaled by c, sigma_allow by c / StressScale()
/// (so that the allowed deflection never exceeds what leaves of either kind allow).
SpringParams CorrectedSpringParams(const SpringParams& nominal, const SpringCorrection& correction);

/// The table, or why there is none.
struct SpringTableBuild {
  std::unique_ptr<SpringTableStorage> table;
  std::string error;
};

/// Tabulates the elastica (vsa::elastica) for `params`; `source` names the config in messages.
/// Refuses what a table cannot cover well: a stress limit near theta0 = 90 deg (sin(phi) >= 0.9
/// at x_r_max), a deflection limit past 90 deg, or grids below 2 nodes along w or 4 along X, S.
SpringTableBuild BuildSpringTable(const SpringParams& params, const std::string& source,
                                  const SpringTableGrid& grid = {});
/// The table of the corrected spring: its parameters CorrectedSpringParams(nominal, correction),
/// its values the elastica of those at x_r + o at each node x_r (T and k equal to the truth's
/// there), delta_max where the real leaves reach the stress limit. The identity correction gives
/// BuildSpringTable(nominal) bit for bit. Refuses c outside [0.5, 2] and |o| over 2 mm.
SpringTableBuild BuildIdentifiedSpringTable(const SpringParams& nominal, const SpringCorrection& correction,
                                            const std::string& source, const SpringTableGrid& grid = {});

/// A table built at run time (generator, tests): owns its arrays; data() is what SpringTable reads.
/// Neither copied nor moved, so data()'s pointers stay valid for its lifetime.
class SpringTableStorage {
 public:
  SpringTableStorage() = default;
  SpringTableStorage(const SpringTableStorage&) = delete;
  SpringTableStorage& operator=(const SpringTableStorage&) = delete;

  const SpringTableData& data() const { return data_; }

 private:
  friend SpringTableBuild BuildIdentifiedSpringTable(const SpringParams&, const SpringCorrection&,
                                                     const std::string&, const SpringTableGrid&);
  std::string source_;
  std::vector<double> ratios_;
  std::vector<double> X_per_delta_max_;
  std::vector<double> arc_ratio_;
  SpringTableData data_;
};

/// The C++ source of a table: its arrays as constexpr data and DefaultSpringTableData()
/// (the header vsa/spring/default_spring_table.h declares it). Doubles round-trip exactly.
std::string SpringTableSource(const SpringTableData& data);

}  // namespace vsa
