// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <string>

#include "vsa/control/command_limits.h"
#include "vsa/sim/cantilever.h"
#include "vsa/spring/spring_model.h"

namespace vsa::model_cli {

/// Shortest text that reads back to the same double (the CSV; never NaN or -0 here).
std::string Number(double v);

/// One JSON object: model, delta_rad, x_r_m, tau_Nm, k_Nm_per_rad, phi_rad, F_ax_N, tau_d_Nm,
/// tau_d_eq10_Nm, delta_max_rad, valid, and reason when invalid.
std::string PointJson(const char* model, double delta_rad, double x_r_m, const SpringState& s);

/// The CSV header of the sweeps, and one row (invalid rows: valid = 0 and zeros).
const char* SweepCsvHeader();
std::string SweepCsvRow(const char* model, double delta_rad, double x_r_m, const SpringState& s);

/// {"k_Nm_per_rad", "delta_rad", "x_r_m", "x_r_nearest_m", "k_nearest_Nm_per_rad", "valid", "reason"}
std::string InverseJson(double k_Nm_per_rad, double delta_rad, const SpringInverse& inverse);

/// {"alpha", "x_over_s", "y_over_s", "theta0_rad"}
std::string CantileverJson(double alpha, const CantileverPoint& p);

/// {"config", then every field of CommandLimits by its name}; config: the file the limits are of.
std::string CommandLimitsJson(const std::string& config, const CommandLimits& limits);

}  // namespace vsa::model_cli
