// SPDX-License-Identifier: Apache-2.0
#pragma once

// How the plant's real spring differs from the nominal one (config/sim_plant.yaml, spring.truth_*).
// The firmware's table is made from the nominal spring parameters; real leaves are not nominal
// (stiffness goes with E h^3: +-5 % in thickness is +-16 % in k) and differ from each other, and
// the rollers do not stand exactly where the screw says.
//
// How the leaves combine: the rollers impose the same deflection y at the same x_r on every leaf,
// and both the elastica and the small law solve for the leaf's shape from y / x_r alone (the tip
// slope S of S G(S) = y / x_r, docs/design.md): the shape, phi and the arc length do not depend
// on E I, and the leaf force F = 2 E I S / x_r^2 is linear in it. The eight leaves act in
// parallel, so T = r sum_i F_i = (mean_i f_i) T_nominal exactly, as are k, F_ax (sum F_i tan phi)
// and the mean leaf force: one effective factor, the mean of the per-leaf factors, and no
// approximation in it. (The root stress of each leaf would differ with its h, but the plant's
// truth has no stress limit.)

#include <string>
#include <vector>

#include "vsa/sim/plant_sim_config.h"

namespace vsa::sim {

/// The drawn truth: each leaf's E h^3 relative to nominal and the rollers' offset.
struct SpringTruthPerturbation {
  double eh3_factor = 1.0;           ///< the common factor drawn in 1 +- truth_eh3_spread
  std::vector<double> leaf_factors;  ///< each leaf's E h^3 / nominal (eh3_factor times its own
                                     ///< draw); empty: every leaf at eh3_factor
  double roller_offset_m = 0.0;      ///< the truth is evaluated at x_r + this

  /// The factor T, k, F_ax and the mean leaf force are scaled by: the leaves' mean (see above).
  double StiffnessFactor() const;
  /// True when this is the nominal spring (factor exactly 1, no offset).
  bool Nominal() const;
};

/// The draws of `spring` for `n_leaves` leaves: nominal (factor 1, no leaf factors, offset 0) when
/// spring.truth_seed is 0; else, from GaussianNoise seeded with truth_seed (integer arithmetic: the
/// same truth for one seed on every machine), in this order: u0 -> eh3_factor = 1 + s (2 u0 - 1),
/// u1..un -> leaf i = eh3_factor (1 + l (2 u_i - 1)), u(n+1) -> roller_offset_m = o (2 u - 1), with
/// s, l, o the spreads. Each draw is inside its bound (u is in (0, 1]).
SpringTruthPerturbation DrawSpringTruth(const SpringSimConfig& spring, int n_leaves);

/// One line for the plant's start-up message: the seed, the drawn E h^3 factor, each leaf's factor,
/// their mean (the stiffness factor) and the roller offset, each with the bound it was drawn in;
/// "spring truth: nominal (spring.truth_seed 0)" for seed 0.
std::string DescribeSpringTruth(const SpringSimConfig& spring, const SpringTruthPerturbation& truth);

}  // namespace vsa::sim
