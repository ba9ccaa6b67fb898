// SPDX-License-Identifier: Apache-2.0
#include "vsa/table_gen/spring_table_builder.h"

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "vsa/sim/cantilever.h"
#include "vsa/sim/elastica_spring_model.h"

namespace vsa {

namespace {

// Ghost nodes by cubic extrapolation from the four nearest nodes (exact for cubics): ghosts keep
// Catmull-Rom interpolation local at the edges without sampling outside the envelope.
double Extrapolate(double f0, double f1, double f2, double f3) {
  return 4.0 * f0 - 6.0 * f1 + 4.0 * f2 - f3;
}

// v has n + 2 entries spaced by `step`, nodes at 1 .. n: fill v[0] and v[n + 1].
void FillGhosts(std::vector<double>& v, std::size_t first, std::size_t step, std::size_t n) {
  const auto at = [&](std::size_t i) -> double& { return v[first + i * step]; };
  at(0) = Extrapolate(at(1), at(2), at(3), at(4));
  at(n + 1) = Extrapolate(at(n), at(n - 1), at(n - 2), at(n - 3));
}

}  // namespace

SpringParams CorrectedSpringParams(const SpringParams& nominal, const SpringCorrection& correction) {
  SpringParams p = nominal;
  const double c = correction.stiffness_factor;
  p.E_Pa = nominal.E_Pa * c;
  // The model's stress per deflection goes with E (F ~ E I); the leaves' may go with max(c, c^(1/3))
  // (a stiffer modulus, or thicker leaves): allow E-scaled stress up to c / max(c, c^(1/3)) of it.
  p.sigma_allow_Pa = nominal.sigma_allow_Pa * (c / correction.StressScale());
  return p;
}

SpringTableBuild BuildSpringTable(const SpringParams& params, const std::string& source,
                                  const SpringTableGrid& grid) {
  return BuildIdentifiedSpringTable(params, SpringCorrection{}, source, grid);
}

SpringTableBuild BuildIdentifiedSpringTable(const SpringParams& nominal, const SpringCorrection& correction,
                                            const std::string& source, const SpringTableGrid& grid) {
  SpringTableBuild out;
  const bool identity = correction.stiffness_factor == 1.0 && correction.roller_offset_m == 0.0;
  const double o = correction.roller_offset_m;
  if (!identity) {
    if (!(correction.stiffness_factor >= kSpringCorrectionFactorMin &&
          correction.stiffness_factor <= kSpringCorrectionFactorMax)) {
      out.error = "stiffness factor " + std::to_string(correction.stiffness_factor) + ": allowed " +
                  std::to_string(kSpringCorrectionFactorMin) + " to " + std::to_string(kSpringCorrectionFactorMax);
      return out;
    }
    if (!(std::fabs(o) <= kSpringCorrectionOffsetMax_m) || !(nominal.x_r_min_m + o > 0.0) ||
        !(nominal.x_r_max_m + o < nominal.L_m)) {
      out.error = "roller offset " + std::to_string(o) + " m: allowed within +-" +
                  std::to_string(kSpringCorrectionOffsetMax_m) + " m, the rollers staying on the leaf";
      return out;
    }
  }
  // The table's parameters: the corrected ones (nominal for the identity, bit for bit). The
  // spring is evaluated where the rollers really stand, x_r + o.
  const SpringParams params = identity ? nominal : CorrectedSpringParams(nominal, correction);
  if (grid.n_w < 2 || grid.n_X < 4 || grid.n_S < 4 || grid.n_w > 4096 || grid.n_X > 4096 ||
      grid.n_S > 4096) {
    out.error = "table grids need 2 to 4096 nodes along w, 4 to 4096 along X and S";
    return out;
  }
  const ElasticaSpringModel model(params);
  const double EI = params.E_Pa * params.I_m4();
  const double x_min = params.x_r_min_m;
  const double x_max = params.x_r_max_m;
  // sin(phi) as the table computes it, F x_r^2 / (2 E I) with the table's E and x_r: at the stress
  // limit at x_r_max (the largest: delta_max grows with x_r), where the rollers stand at x_max + o.
  const double S_top = params.LeafForceLimit_N(x_max + o) * x_max * x_max / (2.0 * EI);  // o = 0: x_max exactly
  if (!(S_top < 0.9)) {
    out.error = "the stress limit lies too near a 90 degree leaf slope (sin(phi) = " +
                std::to_string(S_top) + " at x_r_max): the table does not cover such springs";
    return out;
  }
  if (!(model.StressLimitedDelta(x_max + o) < 0.5 * 3.14159265358979323846)) {
    out.error = "the deflection limit at x_r_max exceeds 90 degrees: the table does not cover it";
    return out;
  }

  auto storage = std::make_unique<SpringTableStorage>();
  SpringTableStorage& s = *storage;
  const std::size_t n_w = static_cast<std::size_t>(grid.n_w);
  const std::size_t n_X = static_cast<std::size_t>(grid.n_X);
  const std::size_t n_S = static_cast<std::size_t>(grid.n_S);
  const std::size_t stride = n_X + 2;
  std::vector<double> tau;
  std::vector<double> k;
  std::vector<double>& q = s.X_per_delta_max_;
  tau.assign(n_w * stride, 0.0);
  k.assign(n_w * stride, 0.0);
  q.assign(stride, 0.0);

  const double c = 3.0 * static_cast<double>(params.n_leaves) * EI * params.r_m * params.r_m;
  const double X0 = x_min * x_min;
  const double X1 = x_max * x_max;
  for (std::size_t j = 0; j < n_X; ++j) {
    const double X = j + 1 == n_X ? X1 : X0 + (X1 - X0) * static_cast<double>(j) /
                                              static_cast<double>(n_X - 1);
    const double x = std::sqrt(X);
    const double delta_max = model.StressLimitedDelta(x + o);
    q[j + 1] = X / delta_max;
    for (std::size_t i = 0; i < n_w; ++i) {
      double& tau_ij = tau[i * stride + j + 1];
      double& k_ij = k[i * stride + j + 1];
      if (i == 0) {  // delta = 0: both ratios are exactly 1 in the limit where the rollers stand
        const double ratio = identity ? 1.0 : X * x / ((x + o) * (x + o) * (x + o));  // (x_r / (x_r + o))^3
        tau_ij = ratio;
        k_ij = ratio;
        continue;
      }
      const double w = static_cast<double>(i) / static_cast<double>(n_w - 1);
      const double delta = std::sqrt(w) * delta_max;
      const ElasticaPoint p = model.Solve(delta, x + o);
      if (!p.solved) {
        out.error = "the elastica has no solution at delta = " + std::to_string(delta) +
                    " rad, x_r = " + std::to_string(x + o) + " m";
        return out;
      }
      const double x3 = X * x;
      tau_ij = p.state.tau_Nm * x3 / (c * delta);
      k_ij = p.state.k_Nm_per_rad * x3 / c;
    }
  }
  for (std::size_t i = 0; i < n_w; ++i) {  // ghost columns in X
    FillGhosts(tau, i * stride, 1, n_X);
    FillGhosts(k, i * stride, 1, n_X);
  }
  FillGhosts(q, 0, 1, n_X);
  s.ratios_.resize(2 * tau.size());
  for (std::size_t i = 0; i < tau.size(); ++i) {
    s.ratios_[2 * i] = tau[i];
    s.ratios_[2 * i + 1] = k[i];
  }

  std::vector<double>& arc = s.arc_ratio_;
  arc.assign(n_S + 2, 0.0);
  for (std::size_t m = 0; m < n_S; ++m) {
    const double S2 = S_top * S_top * static_cast<double>(m) / static_cast<double>(n_S - 1);
    const double S = std::sqrt(S2);
    arc[m + 1] = EvaluateCantileverIntegrals(S, 1.0 - S).arc;
  }
  FillGhosts(arc, 0, 1, n_S);

  s.source_ = source;
  SpringTableData& d = s.data_;
  d.format = kSpringTableFormat;
  d.params_hash = SpringParamsHash(params);
  d.params = params;
  d.source = s.source_.c_str();
  d.n_w = static_cast<std::uint16_t>(n_w);
  d.n_X = static_cast<std::uint16_t>(n_X);
  d.ratios = s.ratios_.data();
  d.X_per_delta_max = q.data();
  d.n_S = static_cast<std::uint16_t>(n_S);
  d.S_top = S_top;
  d.arc_ratio = arc.data();
  out.table = std::move(storage);
  return out;
}

}  // namespace vsa
