// SPDX-License-Identifier: Apache-2.0
#include "vsa/sim/plant_spring_factory.h"

#include <cmath>
#include <utility>

#include "vsa/sim/small_deflection_spring.h"
#include "vsa/sim/tabulated_spring.h"
#include "vsa/spring/spring_model.h"

#if VSA_PLANT_HAVE_ELASTICA
#include "vsa/sim/elastica_spring_model.h"
#endif

namespace vsa::sim {
namespace {

// The closed-form law with a drawn truth: the law is linear in E I at a given geometry
// (spring_truth.h), so scaling its outputs is exact; phi does not depend on E I.
class PerturbedSpring final : public PlantSpring {
 public:
  PerturbedSpring(std::unique_ptr<PlantSpring> law, double factor, double roller_offset_m)
      : law_(std::move(law)), factor_(factor), offset_m_(roller_offset_m) {}

  PlantSpringForces Evaluate(double delta_rad, double x_r_m) const override {
    PlantSpringForces f = law_->Evaluate(delta_rad, x_r_m + offset_m_);
    f.tau_Nm *= factor_;
    f.k_Nm_per_rad *= factor_;
    f.F_ax_N *= factor_;
    f.F_leaf_N *= factor_;
    return f;
  }
  const char* Name() const override { return law_->Name(); }

 private:
  std::unique_ptr<PlantSpring> law_;
  double factor_;
  double offset_m_;
};

bool CheckTruth(const SpringTruthPerturbation& truth, std::string* error) {
  for (double f : truth.leaf_factors) {
    if (!(f > 0.0) || !std::isfinite(f)) {
      *error = "spring truth: every leaf factor must be finite and > 0";
      return false;
    }
  }
  if (!(truth.eh3_factor > 0.0) || !std::isfinite(truth.eh3_factor)) {
    *error = "spring truth: the E h^3 factor must be finite and > 0";
    return false;
  }
  if (!(std::fabs(truth.roller_offset_m) <= kMaxTruthRollerOffset_m)) {
    *error = "spring truth: the roller offset must be in [-0.002, 0.002] m";
    return false;
  }
  return true;
}

}  // namespace

bool ElasticaAvailable() { return VSA_PLANT_HAVE_ELASTICA != 0; }

std::unique_ptr<PlantSpring> MakePlantSpring(const ActuatorConfig& actuator, const SpringSimConfig& spring,
                                             std::string* error) {
  return MakePlantSpring(actuator, spring, DrawSpringTruth(spring, actuator.spring.n_leaves), error);
}

std::unique_ptr<PlantSpring> MakePlantSpring(const ActuatorConfig& actuator, const SpringSimConfig& spring,
                                             const SpringTruthPerturbation& truth, std::string* error) {
  const SpringParams params = SpringParamsFromConfig(actuator);
  if (!CheckTruth(truth, error)) return nullptr;
  // Both exact for the nominal truth: x * 1.0 == x and x + 0.0 == x, so seed 0 is today's spring.
  const double factor = truth.StiffnessFactor();
  const double offset_m = truth.roller_offset_m;
  if (spring.model == static_cast<int>(SpringTruth::kSmallDeflection)) {
    auto law = std::make_unique<SmallDeflectionSpring>(params);
    if (truth.Nominal()) return law;
    return std::make_unique<PerturbedSpring>(std::move(law), factor, offset_m);
  }
  if (spring.model != static_cast<int>(SpringTruth::kElasticaTable)) {
    *error = "spring.model: must be 1 (elastica table) or 2 (small-deflection closed form), got " +
             std::to_string(spring.model);
    return nullptr;
  }
#if VSA_PLANT_HAVE_ELASTICA
  const ElasticaSpringModel elastica(params);
  const SpringGrid grid =
      SpringGrid::ForSpring(params, spring.table_x_r_points, spring.table_delta_points, spring.table_delta_range);
  // The real spring keeps pushing past the allowed stress: sample without the stress limit, but
  // only while the bent leaf reaches the roller (s <= L); the table continues past that.
  // The grid stays the nominal one over the screw's x_r (the table clamps x_r to it); the truth at
  // a node is the real spring there: the leaves' factor times the elastica where the rollers
  // really stand, x_r + offset (kept on the leaf by CheckPlantSimConfig).
  auto law = [&elastica, factor, offset_m](double delta_rad, double x_r_m) {
    const SpringState s = elastica.EvaluateUnlimited(delta_rad, x_r_m + offset_m);
    return SpringSample{s.valid, PlantSpringForces{factor * s.tau_Nm, factor * s.k_Nm_per_rad, factor * s.F_ax_N,
                                                   s.phi_rad, factor * s.F_leaf_N}};
  };
  return TabulatedSpring::Build(grid, law, "elastica_table", error);
#else
  *error = "spring.model 1 (elastica table) needs the elastica model (sim_plant/spring, vsa::elastica), "
           "which this build does not have; use spring.model 2 (small-deflection closed form)";
  return nullptr;
#endif
}

}  // namespace vsa::sim
