// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/spring_truth.h"

#include <cstdint>
#include <cstdio>

#include "vsa/sim/gaussian_noise.h"

namespace vsa::sim {
namespace {

// In [-1, 1]: u is in (0, 1].
double Symmetric(GaussianNoise& draw) { return 2.0 * draw.Uniform() - 1.0; }

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

double SpringTruthPerturbation::StiffnessFactor() const {
  if (leaf_factors.empty()) return eh3_factor;
  double sum = 0.0;
  for (double f : leaf_factors) sum += f;
  return sum / static_cast<double>(leaf_factors.size());
}

bool SpringTruthPerturbation::Nominal() const { return StiffnessFactor() == 1.0 && roller_offset_m == 0.0; }

SpringTruthPerturbation DrawSpringTruth(const SpringSimConfig& spring, int n_leaves) {
  SpringTruthPerturbation truth;
  if (spring.truth_seed <= 0) return truth;
  GaussianNoise draw(static_cast<std::uint64_t>(spring.truth_seed));
  truth.eh3_factor = 1.0 + spring.truth_eh3_spread * Symmetric(draw);
  truth.leaf_factors.reserve(static_cast<std::size_t>(n_leaves > 0 ? n_leaves : 0));
  for (int i = 0; i < n_leaves; ++i) {
    truth.leaf_factors.push_back(truth.eh3_factor * (1.0 + spring.truth_leaf_spread * Symmetric(draw)));
  }
  truth.roller_offset_m = spring.truth_roller_offset_m * Symmetric(draw);
  return truth;
}

std::string DescribeSpringTruth(const SpringSimConfig& spring, const SpringTruthPerturbation& truth) {
  if (spring.truth_seed <= 0) return "spring truth: nominal (spring.truth_seed 0)";
  std::string text = "spring truth: seed " + std::to_string(spring.truth_seed) + ": E h^3 x" +
                     Format("%.6f", truth.eh3_factor) + " (drawn in 1 +- " + Format("%g", spring.truth_eh3_spread) +
                     "), leaves x [";
  for (std::size_t i = 0; i < truth.leaf_factors.size(); ++i) {
    text += (i > 0 ? " " : "") + Format("%.6f", truth.leaf_factors[i]);
  }
  text += "] (+- " + Format("%g", spring.truth_leaf_spread) + " each), stiffness x" +
          Format("%.6f", truth.StiffnessFactor()) + " (their mean), roller offset " +
          Format("%+.6f", truth.roller_offset_m) + " m (drawn in +- " + Format("%g", spring.truth_roller_offset_m) +
          ")";
  return text;
}

}  // namespace vsa::sim
