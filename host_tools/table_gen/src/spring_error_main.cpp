// SPDX-License-Identifier: Apache-2.0
// vsa_spring_error: a spring table against the plant's spring truth (host_tools/vsa spring error
// runs it).
//   vsa_spring_error --config ACTUATOR.yaml --sim-config SIM.yaml [--table FILE] [--json]
//                    [--x-r-points N] [--delta-points N]
// Samples the envelope (x_r over the travel, delta over +- the table's stress-limited delta_max)
// and prints the max and RMS relative error of T and of k, table / truth - 1, and where the max
// is. The table: --table FILE (vsa_table_gen --table-out; an identified one from vsa calibrate
// spring), loaded as the firmware loads it (every check, against the config's spring section);
// without it the nominal one, the firmware's built-in table when the actuator config matches it,
// else the one vsa_table_gen would make from that config. Exit 0, 1 when the table had no answer
// somewhere inside its own envelope, 2 on bad input (naming the file, line and key; the loader's
// refusal among it).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "vsa/app/spring_table_file.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/sim/plant_config_file.h"
#include "vsa/sim/plant_spring_factory.h"
#include "vsa/sim/spring_error.h"
#include "vsa/sim/spring_truth.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/spring_table.h"
#include "vsa/spring/spring_table_check.h"
#include "vsa/table_gen/spring_table_builder.h"

namespace {

int Fail(const std::string& message) {
  std::fprintf(stderr, "vsa_spring_error: error: %s\n", message.c_str());
  return 2;
}

nlohmann::ordered_json StatsJson(const vsa::sim::RelativeErrorStats& s) {
  nlohmann::ordered_json j;
  j["compared"] = s.compared;
  j["max_rel_err"] = s.max_abs;
  j["rms_rel_err"] = s.rms;
  j["max_signed_rel_err"] = s.at_max;
  j["max_at_delta_rad"] = s.max_delta_rad;
  j["max_at_x_r_m"] = s.max_x_r_m;
  return j;
}

void PrintStats(const char* name, const vsa::sim::RelativeErrorStats& s) {
  std::printf("  %-2s max %.4g %% (table / truth - 1 = %+.4g %%) at delta = %+.5f rad, x_r = %.3f mm; RMS %.4g %% "
              "over %d points\n",
              name, 100.0 * s.max_abs, 100.0 * s.at_max, s.max_delta_rad, 1e3 * s.max_x_r_m, 100.0 * s.rms,
              s.compared);
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  std::string sim_config_path;
  std::string table_path;
  bool json = false;
  vsa::sim::SpringErrorSampling sampling;
  CLI::App app("vsa_spring_error: a spring table (the nominal one, or a file) against the plant's spring truth",
               "vsa_spring_error");
  app.add_option("--config", config_path, "actuator config (its spring section: the nominal table)")
      ->required()
      ->type_name("FILE");
  app.add_option("--sim-config", sim_config_path, "plant sim config (its spring.truth_*: the truth)")
      ->required()
      ->type_name("FILE");
  app.add_option("--table", table_path, "a table file (nominal or identified) instead of the nominal table")
      ->type_name("FILE");
  app.add_flag("--json", json, "one JSON object instead of the text");
  app.add_option("--x-r-points", sampling.x_r_points, "x_r samples over the travel (default 81)")
      ->type_name("N")
      ->check(CLI::Range(2, 100000));
  app.add_option("--delta-points", sampling.delta_points, "delta samples over +- delta_max at each x_r (default 201)")
      ->type_name("N")
      ->check(CLI::Range(2, 100000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    return Fail(e.what());
  }

  const vsa::ConfigLoad actuator = vsa::LoadActuatorConfig(config_path);
  if (!actuator.ok) return Fail(actuator.error);
  const vsa::sim::PlantSimConfigLoad sim = vsa::sim::LoadPlantSimConfig(sim_config_path, actuator.config);
  if (!sim.ok) return Fail(sim.error);

  // A table file as the firmware loads it; else the firmware's own table when it was made from
  // this spring, else the one the generator would make.
  vsa::app::SpringTableFileLoad file;
  const vsa::SpringTableData& built_in = vsa::DefaultSpringTableData();
  vsa::SpringTableBuild build;
  const char* kind = "file";
  const vsa::SpringTableData* data = nullptr;
  if (!table_path.empty()) {
    file = vsa::app::LoadSpringTableFile(table_path, actuator.config);
    if (!file.table) return Fail(file.error);
    data = &file.table->data();
  } else if (vsa::CheckSpringTableMatches(built_in, actuator.config).ok) {
    kind = "built_in";
    data = &built_in;
  } else {
    build = vsa::BuildSpringTable(vsa::SpringParamsFromConfig(actuator.config), config_path);
    if (!build.table) return Fail(config_path + ": spring: " + build.error);
    kind = "built_from_config";
    data = &build.table->data();
  }
  const vsa::SpringTable table(*data);

  const vsa::sim::SpringTruthPerturbation truth =
      vsa::sim::DrawSpringTruth(sim.config.spring, actuator.config.spring.n_leaves);
  std::string error;
  const std::unique_ptr<vsa::sim::PlantSpring> spring =
      vsa::sim::MakePlantSpring(actuator.config, sim.config.spring, truth, &error);
  if (!spring) return Fail(sim_config_path + ": spring: " + error);

  // The envelope's torque floor from the config's (nominal) leaves, for a file too; the deflections
  // over the table's own delta_max (where the firmware runs with it).
  const vsa::sim::SpringErrorReport report =
      vsa::sim::MeasureSpringError(table, vsa::SpringParamsFromConfig(actuator.config), *spring, sampling);
  if (json) {
    nlohmann::ordered_json j;
    j["config"] = config_path;
    j["sim_config"] = sim_config_path;
    j["table"] = kind;
    if (file.table) {
      const vsa::app::SpringTableIdentification& id = file.table->identification();
      j["table_file"] = table_path;
      j["table_origin"] = vsa::app::SpringTableOriginName(file.table->origin());
      j["table_source"] = data->source;
      j["table_sha256"] = file.sha256;
      nlohmann::ordered_json fit;
      fit["stiffness_factor"] = id.stiffness_factor;
      fit["roller_offset_m"] = id.roller_offset_m;
      fit["stress_scale"] = id.stress_scale;
      fit["fit_rms"] = id.fit_rms;
      fit["fit_points"] = id.fit_points;
      j["identification"] = fit;
    }
    j["truth_model"] = spring->Name();
    nlohmann::ordered_json t;
    t["seed"] = sim.config.spring.truth_seed;
    t["eh3_factor"] = truth.eh3_factor;
    t["leaf_factors"] = truth.leaf_factors;
    t["stiffness_factor"] = truth.StiffnessFactor();
    t["roller_offset_m"] = truth.roller_offset_m;
    j["truth"] = t;
    j["x_r_points"] = sampling.x_r_points;
    j["delta_points"] = sampling.delta_points;
    j["points"] = report.points;
    j["invalid"] = report.invalid;
    j["tau_floor_Nm"] = report.tau_floor_Nm;
    j["tau"] = StatsJson(report.tau);
    j["k"] = StatsJson(report.k);
    std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
  } else {
    if (file.table) {
      std::printf("the spring table %s (%s, from %s) against the plant's truth (%s, %s)\n", table_path.c_str(),
                  vsa::app::SpringTableOriginName(file.table->origin()), data->source, sim_config_path.c_str(),
                  spring->Name());
    } else {
      std::printf("the nominal spring table (%s, %s) against the plant's truth (%s, %s)\n", config_path.c_str(),
                  data == &built_in ? "the firmware's built-in table" : "built from it",
                  sim_config_path.c_str(), spring->Name());
    }
    std::printf("  %s\n", vsa::sim::DescribeSpringTruth(sim.config.spring, truth).c_str());
    std::printf("  relative error table / truth - 1 over %d x %d points of the envelope (x_r over the travel, "
                "|delta| <= delta_max(x_r)); T where |T| > %.4g N·m\n",
                sampling.x_r_points, sampling.delta_points, report.tau_floor_Nm);
    PrintStats("T", report.tau);
    PrintStats("k", report.k);
    if (report.invalid > 0) std::printf("  the table had no answer at %d points\n", report.invalid);
  }
  return report.invalid == 0 ? 0 : 1;
}
