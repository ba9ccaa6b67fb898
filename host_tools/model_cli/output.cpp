// SPDX-License-Identifier: Apache-2.0
#include "output.h"

#include <charconv>
#include <cmath>

#include <nlohmann/json.hpp>

namespace vsa::model_cli {

namespace {

// Keys in the order written (the contract lists them so); nlohmann writes doubles as the
// shortest text that reads back to the same double, and escapes strings.
using Json = nlohmann::ordered_json;

// What the CSV's Number() writes, as a JSON number: no NaN (never reached: models zero every
// field of an invalid state) and no -0.
double Finite(double v) { return std::isfinite(v) && v != 0.0 ? v : 0.0; }

// One line; bytes of a path that are not UTF-8 become U+FFFD instead of an exception.
std::string Dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

}  // namespace

std::string Number(double v) {
  v = Finite(v);
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string PointJson(const char* model, double delta_rad, double x_r_m, const SpringState& s) {
  Json j;
  j["model"] = model;
  j["delta_rad"] = Finite(delta_rad);
  j["x_r_m"] = Finite(x_r_m);
  j["tau_Nm"] = Finite(s.tau_Nm);
  j["k_Nm_per_rad"] = Finite(s.k_Nm_per_rad);
  j["phi_rad"] = Finite(s.phi_rad);
  j["F_ax_N"] = Finite(s.F_ax_N);
  j["tau_d_Nm"] = Finite(s.tau_d_Nm);
  j["tau_d_eq10_Nm"] = Finite(s.tau_d_eq10_Nm);
  j["delta_max_rad"] = Finite(s.delta_max_rad);
  j["valid"] = s.valid;
  if (!s.valid) j["reason"] = SpringReasonName(s.reason);
  return Dump(j);
}

const char* SweepCsvHeader() {
  return "model,delta_rad,x_r_m,tau_Nm,k_Nm_per_rad,phi_rad,F_ax_N,tau_d_Nm,tau_d_eq10_Nm,"
         "delta_max_rad,valid,reason";
}

std::string SweepCsvRow(const char* model, double delta_rad, double x_r_m, const SpringState& s) {
  std::string row = model;
  for (const double v : {delta_rad, x_r_m, s.tau_Nm, s.k_Nm_per_rad, s.phi_rad, s.F_ax_N,
                         s.tau_d_Nm, s.tau_d_eq10_Nm, s.delta_max_rad}) {
    row += "," + Number(v);
  }
  return row + (s.valid ? ",1," : ",0,") + SpringReasonName(s.reason);
}

std::string InverseJson(double k_Nm_per_rad, double delta_rad, const SpringInverse& inverse) {
  Json j;
  j["k_Nm_per_rad"] = Finite(k_Nm_per_rad);
  j["delta_rad"] = Finite(delta_rad);
  j["x_r_m"] = Finite(inverse.x_r_m);
  j["x_r_nearest_m"] = Finite(inverse.x_r_nearest_m);
  j["k_nearest_Nm_per_rad"] = Finite(inverse.k_nearest_Nm_per_rad);
  j["valid"] = inverse.valid;
  j["reason"] = SpringReasonName(inverse.reason);
  return Dump(j);
}

std::string CantileverJson(double alpha, const CantileverPoint& p) {
  Json j;
  j["alpha"] = Finite(alpha);
  j["x_over_s"] = Finite(p.x_over_s);
  j["y_over_s"] = Finite(p.y_over_s);
  j["theta0_rad"] = Finite(p.theta0_rad);
  return Dump(j);
}

std::string CommandLimitsJson(const std::string& config, const CommandLimits& l) {
  Json j;
  j["config"] = config;
  j["k_min_Nm_per_rad"] = Finite(l.k_min_Nm_per_rad);
  j["k_max_Nm_per_rad"] = Finite(l.k_max_Nm_per_rad);
  j["x_r_min_m"] = Finite(l.x_r_min_m);
  j["x_r_max_m"] = Finite(l.x_r_max_m);
  j["equilibrium_min_rad"] = Finite(l.equilibrium_min_rad);
  j["equilibrium_max_rad"] = Finite(l.equilibrium_max_rad);
  j["sweep_period_min_s"] = Finite(l.sweep_period_min_s);
  j["sweep_period_max_s"] = Finite(l.sweep_period_max_s);
  j["deflection_use_fraction"] = Finite(l.deflection_use_fraction);
  j["stiffness_Nm_per_rad"] = Finite(l.stiffness_Nm_per_rad);
  j["torque_max_Nm"] = Finite(l.torque_max_Nm);
  return Dump(j);
}

}  // namespace vsa::model_cli
