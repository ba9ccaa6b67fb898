// SPDX-License-Identifier: Apache-2.0
#pragma once

// The remedy the M4F figures point to, measured rather than guessed: SpringTable::Evaluate's
// path (the largest share of an Update) in `float`, which the M4F's FPU does in hardware, over a
// float copy of the generated table. The harness compares it with the double table the core runs
// on the session's own (delta, x_r) points: instructions per call and relative error of T, k and
// tau_d. A probe in the test, not a second core: the core stays double.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "vsa/spring/spring_table.h"

namespace vsa::mcu_session {

struct FloatSpring {
  bool valid = false;
  float tau_Nm = 0.0f, k_Nm_per_rad = 0.0f, tau_d_Nm = 0.0f, phi_rad = 0.0f;
};

class FloatSpringProbe {
 public:
  static constexpr std::size_t kMaxRatios = 2 * 160 * 24, kMaxX = 24, kMaxS = 160;

  /// False when the table is larger than the probe's static arrays.
  bool Load(const SpringTableData& d) {
    const std::size_t n_ratios = 2u * d.n_w * (d.n_X + 2u);
    if (n_ratios > kMaxRatios || d.n_X + 2u > kMaxX || d.n_S + 2u > kMaxS) return false;
    for (std::size_t i = 0; i < n_ratios; ++i) ratios_[i] = static_cast<float>(d.ratios[i]);
    for (std::size_t i = 0; i < d.n_X + 2u; ++i) X_per_dmax_[i] = static_cast<float>(d.X_per_delta_max[i]);
    for (std::size_t i = 0; i < d.n_S + 2u; ++i) arc_[i] = static_cast<float>(d.arc_ratio[i]);
    const SpringParams& p = d.params;
    const double EI = p.E_Pa * p.I_m4();
    const double n = static_cast<double>(p.n_leaves);
    const double c_Nm3 = 3.0 * n * EI * p.r_m * p.r_m;
    n_w_ = d.n_w;
    n_X_ = d.n_X;
    n_S_ = d.n_S;
    stride_ = 2u * (d.n_X + 2u);
    x_min_ = static_cast<float>(p.x_r_min_m);
    x_max_ = static_cast<float>(p.x_r_max_m);
    L_ = static_cast<float>(p.L_m);
    X_min_ = static_cast<float>(p.x_r_min_m * p.x_r_min_m);
    X_inv_step_ = static_cast<float>((d.n_X - 1.0) / (p.x_r_max_m * p.x_r_max_m - p.x_r_min_m * p.x_r_min_m));
    S2_inv_step_ = static_cast<float>((d.n_S - 1.0) / (d.S_top * d.S_top));
    w_scale_ = static_cast<float>(d.n_w - 1.0);
    c_Nm3_ = static_cast<float>(c_Nm3);
    c_per_nr_ = static_cast<float>(c_Nm3 / (n * p.r_m));
    c_S_ = static_cast<float>(c_Nm3 / (n * p.r_m) / (2.0 * EI));
    n_r_ = static_cast<float>(n * p.r_m);
    n_ = static_cast<float>(n);
    lead_per_2pi_ = static_cast<float>(p.lead_m_per_rev * 0.5 / 3.14159265358979323846);
    leaf_end_reachable_ = p.x_r_max_m * d.arc_ratio[d.n_S] > p.L_m;
    return true;
  }

  FloatSpring Evaluate(float delta_rad, float x_r_m) const {
    FloatSpring out;
    if (!(x_r_m >= x_min_ && x_r_m <= x_max_)) return out;
    const float inv_x = 1.0f / x_r_m;
    const float X = x_r_m * x_r_m;
    const Cell cx = Locate((X - X_min_) * X_inv_step_, n_X_);
    const float X_per_dmax = Interp(X_per_dmax_, cx);
    const float a = std::fabs(delta_rad);
    if (!(a * X_per_dmax <= X)) return out;  // past delta_max = X / X_per_dmax
    const float inv_X = inv_x * inv_x;
    const float u = a * X_per_dmax * inv_X;
    float f = u * u * w_scale_;
    if (!(f > 0.0f)) f = 0.0f;
    if (f > w_scale_) f = w_scale_;
    std::size_t iw = static_cast<std::size_t>(f);
    if (iw + 2 > n_w_) iw = n_w_ - 2u;
    const float t = f - static_cast<float>(iw);
    const float* v = ratios_ + iw * stride_ + 2 * cx.base;
    const float* w = v + stride_;
    const float tau0 = cx.w[0] * v[0] + cx.w[1] * v[2] + cx.w[2] * v[4] + cx.w[3] * v[6];
    const float k0 = cx.w[0] * v[1] + cx.w[1] * v[3] + cx.w[2] * v[5] + cx.w[3] * v[7];
    const float tau1 = cx.w[0] * w[0] + cx.w[1] * w[2] + cx.w[2] * w[4] + cx.w[3] * w[6];
    const float k1 = cx.w[0] * w[1] + cx.w[1] * w[3] + cx.w[2] * w[5] + cx.w[3] * w[7];
    const float tau_ratio = tau0 + t * (tau1 - tau0), k_ratio = k0 + t * (k1 - k0);
    const float inv_x3 = inv_X * inv_x;
    const float F_N = c_per_nr_ * a * inv_x3 * tau_ratio;
    const float S = c_S_ * a * inv_x * tau_ratio;
    if (!(S < 1.0f)) return out;
    if (leaf_end_reachable_) {
      const float arc = Interp(arc_, Locate(S * S * S2_inv_step_, n_S_));
      if (x_r_m * arc > L_) return out;
    }
    const float tan_phi = S / std::sqrt(1.0f - S * S);
    const float tau_abs = F_N * n_r_;
    out.valid = true;
    out.tau_Nm = delta_rad < 0.0f ? -tau_abs : tau_abs;
    out.k_Nm_per_rad = c_Nm3_ * inv_x3 * k_ratio;
    out.tau_d_Nm = n_ * F_N * tan_phi * lead_per_2pi_;
    out.phi_rad = std::asin(S);  // as the double table does (the controller does not use it)
    return out;
  }

 private:
  struct Cell {
    std::size_t base = 0;
    float w[4] = {0.0f, 0.0f, 1.0f, 0.0f};
  };
  static Cell Locate(float f, std::size_t n) {
    const float last = static_cast<float>(n - 1);
    if (!(f > 0.0f)) f = 0.0f;
    if (f > last) f = last;
    std::size_t i = static_cast<std::size_t>(f);
    if (i > n - 2) i = n - 2;
    const float t = f - static_cast<float>(i);
    const float t2 = t * t, t3 = t2 * t;
    Cell c;
    c.base = i;
    c.w[0] = t * (t * (1.0f - 0.5f * t) - 0.5f);
    c.w[1] = t2 * (1.5f * t - 2.5f) + 1.0f;
    c.w[2] = t * (t * (2.0f - 1.5f * t) + 0.5f);
    c.w[3] = 0.5f * (t3 - t2);
    return c;
  }
  static float Interp(const float* v, const Cell& c) {
    const float* p = v + c.base;
    return c.w[0] * p[0] + c.w[1] * p[1] + c.w[2] * p[2] + c.w[3] * p[3];
  }

  float ratios_[kMaxRatios] = {};
  float X_per_dmax_[kMaxX] = {};
  float arc_[kMaxS] = {};
  std::size_t n_w_ = 0, n_X_ = 0, n_S_ = 0, stride_ = 0;
  float x_min_ = 0, x_max_ = 0, L_ = 0, X_min_ = 0, X_inv_step_ = 0, S2_inv_step_ = 0, w_scale_ = 0;
  float c_Nm3_ = 0, c_per_nr_ = 0, c_S_ = 0, n_r_ = 0, n_ = 0, lead_per_2pi_ = 0;
  bool leaf_end_reachable_ = false;
};

}  // namespace vsa::mcu_session
