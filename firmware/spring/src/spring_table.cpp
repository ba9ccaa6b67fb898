// SPDX-License-Identifier: Apache-2.0
#include "vsa/spring/spring_table.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "inverse_search.h"
#include "vsa/spring/spring_outputs.h"

namespace vsa {

namespace {

template <typename Cell>
double Interp1(const double* v, const Cell& c) {
  const double* p = v + c.base;
  return c.w[0] * p[0] + c.w[1] * p[1] + c.w[2] * p[2] + c.w[3] * p[3];
}

template <typename Cell>
double Slope1(const double* v, const Cell& c) {
  const double* p = v + c.base;
  return c.dw[0] * p[0] + c.dw[1] * p[1] + c.dw[2] * p[2] + c.dw[3] * p[3];
}

// The ratios at fraction t between two rows of the table, each contracted with the X weights b:
// `v` holds pairs {tau_ratio, k_ratio}, `stride` doubles a row, so both ratios share one pass: as
// two-lane vectors with GCC/Clang (SSE2, NEON, or scalar code on an FPU without them).
struct RatioPair {
  double tau = 0.0;
  double k = 0.0;
};
#if defined(__GNUC__)
typedef double Lanes2 __attribute__((vector_size(16)));
inline Lanes2 LoadPair(const double* p) {
  Lanes2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline Lanes2 Row(const double* v, const double* b) {
  return b[0] * LoadPair(v) + b[1] * LoadPair(v + 2) + b[2] * LoadPair(v + 4) +
         b[3] * LoadPair(v + 6);
}
RatioPair Contract(const double* v, std::size_t stride, double t, const double* b) {
  const Lanes2 r0 = Row(v, b);
  const Lanes2 sum = r0 + t * (Row(v + stride, b) - r0);
  return {sum[0], sum[1]};
}
#else
RatioPair Contract(const double* v, std::size_t stride, double t, const double* b) {
  const double* w = v + stride;
  const double tau0 = b[0] * v[0] + b[1] * v[2] + b[2] * v[4] + b[3] * v[6];
  const double k0 = b[0] * v[1] + b[1] * v[3] + b[2] * v[5] + b[3] * v[7];
  const double tau1 = b[0] * w[0] + b[1] * w[2] + b[2] * w[4] + b[3] * w[6];
  const double k1 = b[0] * w[1] + b[1] * w[3] + b[2] * w[5] + b[3] * w[7];
  return {tau0 + t * (tau1 - tau0), k0 + t * (k1 - k0)};
}
#endif

// cbrt(z) to within 2e-5 for z > 0: a first guess from the bits (the exponent divided by three,
// good to 3 %), then one Halley step. Plenty for the start of the inverse's Newton iteration, at a
// fraction of libm's cbrt, which costs about as much as a table lookup.
double RoughCbrt(double z) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &z, sizeof bits);
  bits = bits / 3 + 0x2a9f7893782da1ceULL;
  double y = 0.0;
  std::memcpy(&y, &bits, sizeof y);
  return y * (y * y * y + 2.0 * z) / (2.0 * y * y * y + z);  // one Halley step: within 2e-5
}

// k_ratio between two rows and its derivatives along w (per node step) and X (per node step).
struct RatioWithSlopes {
  double value = 0.0;
  double d_w = 0.0;
  double d_X = 0.0;
};
RatioWithSlopes ContractK(const double* v, std::size_t stride, double t, const double* b,
                          const double* db) {
  const double* w = v + stride;
  const double k0 = b[0] * v[1] + b[1] * v[3] + b[2] * v[5] + b[3] * v[7];
  const double k1 = b[0] * w[1] + b[1] * w[3] + b[2] * w[5] + b[3] * w[7];
  const double s0 = db[0] * v[1] + db[1] * v[3] + db[2] * v[5] + db[3] * v[7];
  const double s1 = db[0] * w[1] + db[1] * w[3] + db[2] * w[5] + db[3] * w[7];
  return {k0 + t * (k1 - k0), k1 - k0, s0 + t * (s1 - s0)};
}

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

ConfigError CheckSpringTableData(const SpringTableData& d) {
  if (d.format != kSpringTableFormat) {
    return {"spring_table.format", "table format differs from this firmware's: regenerate it"};
  }
  if (d.n_w < 2 || d.n_X < 4 || d.n_S < 4) {
    return {"spring_table.n", "table grids need at least 2 nodes along w, 4 along X and S"};
  }
  if (d.ratios == nullptr || d.X_per_delta_max == nullptr || d.arc_ratio == nullptr) {
    return {"spring_table.arrays", "table arrays missing"};
  }
  const SpringParams& p = d.params;
  if (p.n_leaves < 1 || !Positive(p.E_Pa) || !Positive(p.b_m) || !Positive(p.h_m) ||
      !Positive(p.L_m) || !Positive(p.r_m) || !Positive(p.x_r_min_m) ||
      !(p.x_r_max_m > p.x_r_min_m) || !std::isfinite(p.x_r_max_m) || !Positive(d.S_top) ||
      !(d.S_top < 1.0)) {
    return {"spring_table.params", "table parameters out of range"};
  }
  if (d.params_hash != SpringParamsHash(p)) {
    return {"spring_table.params_hash", "table hash does not match its own parameters"};
  }
  // The values, ghosts included: a lookup reads them all, and a NaN would pass every comparison.
  const std::size_t row = std::size_t{d.n_X} + 2;
  for (std::size_t i = 0; i < 2 * row * d.n_w; ++i) {
    if (!std::isfinite(d.ratios[i])) return {"spring_table.values", "table ratios must be finite numbers"};
  }
  for (std::size_t j = 0; j < row; ++j) {
    if (!std::isfinite(d.X_per_delta_max[j])) {
      return {"spring_table.values", "table x_r^2 / delta_max must be finite numbers"};
    }
  }
  for (std::size_t j = 0; j < std::size_t{d.n_S} + 2; ++j) {
    if (!std::isfinite(d.arc_ratio[j])) return {"spring_table.values", "table arc ratios must be finite numbers"};
  }
  // What the inverse and the deflection limit rely on (SpringInverse): along the travel, at the
  // stored nodes, k falls with x_r (each w row: 3 n E I r^2 / x_r^3 k_ratio, so k_ratio X^-3/2 per
  // node) and delta_max = X / (X / delta_max) is positive and grows with x_r.
  const double X_min = p.x_r_min_m * p.x_r_min_m;
  const double X_step = (p.x_r_max_m * p.x_r_max_m - X_min) / (static_cast<double>(d.n_X) - 1.0);
  double delta_max_before = 0.0;
  for (std::size_t j = 1; j <= d.n_X; ++j) {
    const double X = X_min + static_cast<double>(j - 1) * X_step;
    const double delta_max = X / d.X_per_delta_max[j];
    if (!(delta_max > delta_max_before)) {
      return {"spring_table.delta_max", "table deflection limit must be positive and grow with x_r"};
    }
    delta_max_before = delta_max;
  }
  for (std::size_t i = 0; i < d.n_w; ++i) {
    double k_before = 0.0;
    for (std::size_t j = 1; j <= d.n_X; ++j) {
      const double X = X_min + static_cast<double>(j - 1) * X_step;
      const double k = d.ratios[i * 2 * row + 2 * j + 1] / (X * std::sqrt(X));
      if (!(k > 0.0) || (j > 1 && !(k < k_before))) {
        return {"spring_table.stiffness",
                "table stiffness must be positive and fall monotonically with x_r at every node"};
      }
      k_before = k;
    }
  }
  return {};
}

std::size_t SpringTableBytes(const SpringTableData& d) {
  const std::size_t grid = std::size_t{d.n_w} * (std::size_t{d.n_X} + 2);
  const std::size_t doubles = 2 * grid + (std::size_t{d.n_X} + 2) + (std::size_t{d.n_S} + 2);
  return sizeof(SpringTableData) + doubles * sizeof(double);
}

SpringTable::SpringTable(const SpringTableData& data)
    : data_(data),
      usable_(CheckSpringTableData(data).ok()),
      stride_(2 * (std::size_t{data.n_X} + 2)),
      X_min_m2_(data.params.x_r_min_m * data.params.x_r_min_m),
      X_inv_step_(0.0),
      w_scale_(static_cast<double>(data.n_w) - 1.0),
      S2_inv_step_(0.0),
      c_Nm3_(0.0),
      c_per_nr_(0.0),
      c_S_(0.0),
      leaf_end_reachable_(false),
      delta_max_at_min_rad_(0.0),
      delta_max_at_max_rad_(0.0) {
  if (!usable_) return;
  const SpringParams& p = data.params;
  const double EI = p.E_Pa * p.I_m4();
  const double n = static_cast<double>(p.n_leaves);
  X_inv_step_ = (static_cast<double>(data.n_X) - 1.0) / (p.x_r_max_m * p.x_r_max_m - X_min_m2_);
  S2_inv_step_ = (static_cast<double>(data.n_S) - 1.0) / (data.S_top * data.S_top);
  c_Nm3_ = 3.0 * n * EI * p.r_m * p.r_m;
  c_per_nr_ = c_Nm3_ / (n * p.r_m);
  c_S_ = c_per_nr_ / (2.0 * EI);
  // s = x_r A(S) grows with x_r and S, S <= S_top: the leaf end is out of reach unless
  // x_r_max A(S_top) > L, and only then does a lookup need the arc length.
  leaf_end_reachable_ = p.x_r_max_m * data.arc_ratio[data.n_S] > p.L_m;
  delta_max_at_min_rad_ = DeltaMax(p.x_r_min_m);
  delta_max_at_max_rad_ = DeltaMax(p.x_r_max_m);
}

// Along X: `f` is the position in node units, 0 .. n - 1, clamped so that a lookup never
// extrapolates. With one ghost node at each end, node i is stored at i + 1, so the cell [i, i + 1]
// uses the stored values i .. i + 3 with Catmull-Rom weights.
template <bool kSlope>
SpringTable::Cell SpringTable::Locate(double f, std::size_t n) {
  const double last = static_cast<double>(n - 1);
  if (!(f > 0.0)) f = 0.0;
  if (f > last) f = last;
  std::size_t i = static_cast<std::size_t>(f);
  if (i > n - 2) i = n - 2;
  const double t = f - static_cast<double>(i);
  const double t2 = t * t;
  const double t3 = t2 * t;
  Cell c;
  c.base = i;
  c.w[0] = t * (t * (1.0 - 0.5 * t) - 0.5);
  c.w[1] = t2 * (1.5 * t - 2.5) + 1.0;
  c.w[2] = t * (t * (2.0 - 1.5 * t) + 0.5);
  c.w[3] = 0.5 * (t3 - t2);
  if constexpr (kSlope) {
    c.dw[0] = 0.5 * (-3.0 * t2 + 4.0 * t - 1.0);
    c.dw[1] = 0.5 * (9.0 * t2 - 10.0 * t);
    c.dw[2] = 0.5 * (-9.0 * t2 + 8.0 * t + 1.0);
    c.dw[3] = 0.5 * (3.0 * t2 - 2.0 * t);
  }
  return c;
}

SpringTable::Cell SpringTable::LocateX(double X_m2) const {
  return Locate<false>((X_m2 - X_min_m2_) * X_inv_step_, data_.n_X);
}

SpringTable::LinearCell SpringTable::LocateW(double w) const {
  double f = w * w_scale_;
  if (!(f > 0.0)) f = 0.0;
  if (f > w_scale_) f = w_scale_;
  std::size_t i = static_cast<std::size_t>(f);
  if (i + 2 > data_.n_w) i = data_.n_w - 2u;
  return {i, f - static_cast<double>(i)};
}

double SpringTable::DeltaMaxAt(double X_m2, double X_per_delta_max) const {
  return X_m2 / X_per_delta_max;
}

double SpringTable::DeltaMax(double x_r_m) const {
  if (!usable_ || CheckSpringInputs(data_.params, 0.0, x_r_m) != SpringReason::kOk) return 0.0;
  const double X = x_r_m * x_r_m;
  return DeltaMaxAt(X, Interp1(data_.X_per_delta_max, LocateX(X)));
}

SpringState SpringTable::Evaluate(double delta_rad, double x_r_m) const {
  const SpringParams& p = data_.params;
  const SpringReason input = CheckSpringInputs(p, delta_rad, x_r_m);
  if (input != SpringReason::kOk) return InvalidSpringState(input);
  if (!usable_) return InvalidSpringState(SpringReason::kNoSolution);

  // One division, early; the stress check's division is off the path to T and k.
  const double inv_x = 1.0 / x_r_m;
  const double X = x_r_m * x_r_m;
  const Cell cx = LocateX(X);
  const double X_per_dmax = Interp1(data_.X_per_delta_max, cx);
  const double delta_max_rad = DeltaMaxAt(X, X_per_dmax);
  const double a = std::fabs(delta_rad);
  if (!(a <= delta_max_rad)) return InvalidSpringState(SpringReason::kStressLimit, delta_max_rad);

  const double inv_X = inv_x * inv_x;
  const double u = a * X_per_dmax * inv_X;  // |delta| / delta_max
  const LinearCell cw = LocateW(u * u);
  const double* stencil = data_.ratios + cw.base * stride_ + 2 * cx.base;
  const RatioPair rho = Contract(stencil, stride_, cw.t, cx.w);
  const double tau_ratio = rho.tau;
  const double k_ratio = rho.k;

  const double inv_x3 = inv_X * inv_x;
  const double F_N = c_per_nr_ * a * inv_x3 * tau_ratio;
  const double S = c_S_ * a * inv_x * tau_ratio;  // sin(phi) = F x_r^2 / (2 E I), exact
  if (!(S < 1.0)) return InvalidSpringState(SpringReason::kNoSolution, delta_max_rad);
  if (leaf_end_reachable_) {
    const double arc = Interp1(data_.arc_ratio, Locate<false>(S * S * S2_inv_step_, data_.n_S));
    if (x_r_m * arc > p.L_m) return InvalidSpringState(SpringReason::kPastLeafEnd, delta_max_rad);
  }
  const double tan_phi = S / std::sqrt(1.0 - S * S);
  return MakeSpringState(p, delta_rad, F_N, std::asin(S), tan_phi, c_Nm3_ * inv_x3 * k_ratio,
                         delta_max_rad);
}

SpringTable::StiffnessSample SpringTable::StiffnessAt(double abs_delta_rad, double x_r_m) const {
  // k alone, and only the checks that can fail inside the travel.
  const double X = x_r_m * x_r_m;
  const Cell cx = LocateX(X);
  const double X_per_dmax = Interp1(data_.X_per_delta_max, cx);
  if (!(abs_delta_rad <= DeltaMaxAt(X, X_per_dmax))) return {SpringReason::kStressLimit, 0.0};
  const double u = abs_delta_rad * X_per_dmax / X;
  const LinearCell cw = LocateW(u * u);
  const double* stencil = data_.ratios + cw.base * stride_ + 2 * cx.base;
  const RatioPair rho = Contract(stencil, stride_, cw.t, cx.w);
  if (leaf_end_reachable_) {
    const double S = c_S_ * abs_delta_rad / x_r_m * rho.tau;
    const double arc = Interp1(data_.arc_ratio, Locate<false>(S * S * S2_inv_step_, data_.n_S));
    if (x_r_m * arc > data_.params.L_m) return {SpringReason::kPastLeafEnd, 0.0};
  }
  return {SpringReason::kOk, c_Nm3_ / (X * x_r_m) * rho.k};
}

SpringTable::RatioSlope SpringTable::StiffnessRatioSlope(double abs_delta_rad, double x_r_m) const {
  // rho(w(X), X) with w = (|delta| r(X) / X)^2, r = X / delta_max: the chain rule through both
  // interpolants' exact derivatives.
  RatioSlope out;
  const double X = x_r_m * x_r_m;
  const Cell cx = Locate<true>((X - X_min_m2_) * X_inv_step_, data_.n_X);
  const double r = Interp1(data_.X_per_delta_max, cx);
  if (!(abs_delta_rad <= DeltaMaxAt(X, r))) return out;
  const double dr_dX = Slope1(data_.X_per_delta_max, cx) * X_inv_step_;
  const double u = abs_delta_rad * r / X;
  const double w = u * u;
  const LinearCell cw = LocateW(w);
  const RatioWithSlopes k = ContractK(data_.ratios + cw.base * stride_ + 2 * cx.base, stride_,
                                      cw.t, cx.w, cx.dw);
  const double rho = k.value;
  const double drho_dw = k.d_w * w_scale_;
  const double drho_dX = k.d_X * X_inv_step_;
  const double dw_dX = 2.0 * w * (dr_dX / r - 1.0 / X);
  out.valid = true;
  out.rho = rho;
  out.drho_dx_per_m = 2.0 * x_r_m * (drho_dw * dw_dX + drho_dX);
  return out;
}

double SpringTable::StressBoundX(double abs_delta_rad) const {
  // The x_r where delta_max(x_r) = |delta|: Newton on X - |delta| r(X) = 0 (r = X / delta_max
  // varies slowly), then outward by ulps until the limit holds exactly as Evaluate checks it.
  const double x_min = data_.params.x_r_min_m;
  const double x_max = data_.params.x_r_max_m;
  double X = x_min * x_min;
  for (int it = 0; it < 8; ++it) {
    const Cell c = Locate<true>((X - X_min_m2_) * X_inv_step_, data_.n_X);
    const double r = Interp1(data_.X_per_delta_max, c);
    const double dr = Slope1(data_.X_per_delta_max, c) * X_inv_step_;
    const double step = (X - abs_delta_rad * r) / (1.0 - abs_delta_rad * dr);
    X -= step;
    if (std::fabs(step) <= 1e-15 * X) break;
  }
  double x = std::clamp(std::sqrt(X), x_min, x_max);
  for (int i = 0; i < 64 && x < x_max && !(abs_delta_rad <= DeltaMax(x)); ++i) {
    x = std::nextafter(x, x_max);
  }
  return x;
}

SpringInverse SpringTable::InverseStiffness(double k_target_Nm_per_rad, double delta_rad) const {
  SpringInverse out;
  if (!usable_) {
    out.reason = SpringReason::kNoSolution;
    return out;
  }
  const double a = std::fabs(delta_rad);
  const double k = k_target_Nm_per_rad;
  const double x_min = data_.params.x_r_min_m;
  const double x_max = data_.params.x_r_max_m;
  const auto stiffness = [this, a](double x) { return StiffnessAt(a, x); };
  const auto delta_max = [this](double x) { return DeltaMax(x); };
  if (leaf_end_reachable_) {  // rare configs: the reachable range has a second, soft-side end
    return detail::InverseSearch(x_min, x_max, k, delta_rad, delta_max, stiffness);
  }
  if (!std::isfinite(k) || !std::isfinite(delta_rad)) return out;
  if (!(a <= delta_max_at_max_rad_)) {
    out.reason = SpringReason::kStressLimit;
    return out;
  }
  // The stress bound x_lo (delta_max(x_lo) = |delta|) is found only when an iterate needs it.
  const bool stress_bound = !(a <= delta_max_at_min_rad_);
  bool have_lo = !stress_bound;
  double x_lo = x_min;
  const auto out_of_reach = [&](double x_end, double k_end) {
    out.reason = x_end == x_max || !stress_bound ? SpringReason::kRollerOutOfTravel
                                                 : SpringReason::kStressLimit;
    out.x_r_nearest_m = x_end;
    out.k_nearest_Nm_per_rad = k_end;
    return out;
  };
  if (!(k > 0.0)) return out_of_reach(x_max, StiffnessAt(a, x_max).k_Nm_per_rad);

  // Newton on G(z) = k z - c rho(x), z = x^3: nearly linear, since rho varies slowly. Steps are
  // taken in z and mapped to x by the series of (1 + e)^(1/3); iterates stay in [x_lo, x_max].
  // Start from the small-deflection answer corrected by the elastica's leading term,
  // k_ratio ~ cos(delta/2) / (1 + 36 S^2 / 35) with S ~ 1.5 r |delta| / x_r (H(S) of cantilever.h):
  // a start within ~0.1 %, so Newton mostly needs two steps.
  const double x_small = RoughCbrt(c_Nm3_ / k);
  const double S0 = 1.5 * data_.params.r_m * a / x_small;
  const double e0 = (1.0 - 0.125 * a * a) / (1.0 + (36.0 / 35.0) * S0 * S0) - 1.0;
  double x = x_small * (1.0 + e0 * (1.0 / 3.0 - e0 / 9.0));
  if (!(x >= x_lo)) x = x_lo;  // NaN too (k denormal)
  if (!(x <= x_max)) x = x_max;
  for (int it = 0; it < 16; ++it) {
    const RatioSlope s = StiffnessRatioSlope(a, x);
    if (!s.valid) {  // x < x_lo: |delta| is past the stress limit here
      if (have_lo) break;
      x_lo = StressBoundX(a);
      have_lo = true;
      x = std::max(x, x_lo);
      continue;
    }
    const double z = x * x * x;
    const double k_here = c_Nm3_ * s.rho / z;
    if (x == x_max && k < k_here) return out_of_reach(x_max, k_here);
    if (have_lo && x == x_lo && k > k_here) return out_of_reach(x_lo, k_here);
    const double G = k * z - c_Nm3_ * s.rho;
    const double dG_dz = k - c_Nm3_ * s.drho_dx_per_m / (3.0 * x * x);
    const double e = std::clamp(-G / (dG_dz * z), -0.5, 0.5);  // relative step in z
    const double cbrt_1_plus_e = 1.0 + e * (1.0 / 3.0 + e * (-1.0 / 9.0 + e * (5.0 / 81.0)));
    const double x_next = std::clamp(x * cbrt_1_plus_e, x_lo, x_max);
    // Quadratic convergence: after a step below 1e-7 the iterate is good to ~1e-14.
    if (std::fabs(x_next - x) <= 1e-7 * x) {
      if (!have_lo && !(a <= DeltaMax(x_next))) {  // converged onto the stress bound from inside
        x_lo = StressBoundX(a);
        have_lo = true;
        x = x_lo;
        continue;
      }
      out.valid = true;
      out.reason = SpringReason::kOk;
      out.x_r_m = x_next;
      out.x_r_nearest_m = x_next;
      const double dk_dx = c_Nm3_ * (s.drho_dx_per_m - 3.0 * s.rho / x) / z;
      out.k_nearest_Nm_per_rad = k_here + dk_dx * (x_next - x);  // k at x_next to ~1e-14
      return out;
    }
    x = x_next;
  }
  // Not converged (never seen): fall back to the bracketed search.
  return detail::InverseSearch(x_min, x_max, k, delta_rad, delta_max, stiffness);
}

}  // namespace vsa
