// SPDX-License-Identifier: Apache-2.0
// vsa_model: the spring models from the command line (host_tools/vsa model ...); see --help.
#include <iostream>
#include <memory>
#include <string>

#include "cli_args.h"
#include "output.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/control/command_limits.h"
#include "vsa/sim/cantilever.h"
#include "vsa/sim/elastica_spring_model.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/small_spring_model.h"
#include "vsa/spring/spring_table.h"
#include "vsa/spring/spring_table_check.h"

namespace {

using vsa::model_cli::CliOptions;
using vsa::model_cli::Mode;

int Fail(const std::string& message) {
  std::cerr << "vsa_model: error: " << message << "\n";
  return 2;
}

// The model the options name, with the parameters of --config (or the built table's).
std::unique_ptr<vsa::SpringModel> MakeModel(const CliOptions& o, std::string* error) {
  const vsa::SpringTableData& table = vsa::DefaultSpringTableData();
  vsa::SpringParams params = table.params;
  if (!o.config.empty()) {
    const vsa::ConfigLoad load = vsa::LoadActuatorConfig(o.config);
    if (!load.ok) {
      *error = load.error;
      return nullptr;
    }
    if (o.model == "table") {
      const vsa::SpringTableCheck check = vsa::CheckSpringTableMatches(table, load.config);
      if (!check.ok) {
        *error = o.config + ": " + check.message;
        return nullptr;
      }
    }
    params = vsa::SpringParamsFromConfig(load.config);
  }
  if (o.model == "small") return std::make_unique<vsa::SmallSpringModel>(params);
  if (o.model == "elastica") return std::make_unique<vsa::ElasticaSpringModel>(params);
  return std::make_unique<vsa::SpringTable>(table);
}

// What the firmware would let an operator command with this config (the table it runs as the
// spring estimate); without --config, the config the table was generated from.
int PrintCommandLimits(const CliOptions& o) {
  const vsa::SpringTableData& table = vsa::DefaultSpringTableData();
  const std::string path = o.config.empty() ? std::string(table.source) : o.config;
  const vsa::ConfigLoad load = vsa::LoadActuatorConfig(path);
  if (!load.ok) return Fail(load.error);
  const vsa::SpringTableCheck check = vsa::CheckSpringTableMatches(table, load.config);
  if (!check.ok) return Fail(path + ": " + check.message);
  const vsa::SpringTable spring(table);
  std::cout << vsa::model_cli::CommandLimitsJson(path, vsa::ComputeCommandLimits(load.config, spring, o.k_Nm_per_rad))
            << "\n";
  std::cout.flush();
  return std::cout ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const vsa::model_cli::CliParse parse = vsa::model_cli::ParseCli(argc, argv);
  if (!parse.ok) return Fail(parse.error + "\n(vsa_model --help shows the usage)");
  const CliOptions& o = parse.options;
  if (o.mode == Mode::kHelp) {
    std::cout << vsa::model_cli::CliUsage();
    return 0;
  }
  if (o.mode == Mode::kCommandLimits) return PrintCommandLimits(o);
  if (o.mode == Mode::kCantilever) {
    const vsa::CantileverPoint p = vsa::CantileverFromLoadIndex(o.alpha);
    if (!p.valid) return Fail("--cantilever: no solution for alpha = " + std::to_string(o.alpha));
    std::cout << vsa::model_cli::CantileverJson(o.alpha, p) << "\n";
    return 0;
  }

  std::string error;
  const std::unique_ptr<vsa::SpringModel> model = MakeModel(o, &error);
  if (!model) return Fail(error);
  const char* name = model->Name();
  switch (o.mode) {
    case Mode::kPoint:
      std::cout << vsa::model_cli::PointJson(name, o.delta_rad, o.x_r_m,
                                             model->Evaluate(o.delta_rad, o.x_r_m))
                << "\n";
      break;
    case Mode::kInverse:
      std::cout << vsa::model_cli::InverseJson(o.k_Nm_per_rad, o.delta_rad,
                                               model->InverseStiffness(o.k_Nm_per_rad, o.delta_rad))
                << "\n";
      break;
    case Mode::kDeltaSweep:
    case Mode::kXrSweep: {
      std::cout << vsa::model_cli::SweepCsvHeader() << "\n";
      const bool over_delta = o.mode == Mode::kDeltaSweep;
      const vsa::model_cli::Sweep& sweep = over_delta ? o.delta_sweep : o.x_r_sweep;
      for (int i = 0; i < sweep.n; ++i) {
        const double delta = over_delta ? sweep.At(i) : o.delta_rad;
        const double x_r = over_delta ? o.x_r_m : sweep.At(i);
        std::cout << vsa::model_cli::SweepCsvRow(name, delta, x_r, model->Evaluate(delta, x_r))
                  << "\n";
      }
      break;
    }
    case Mode::kHelp:
    case Mode::kCantilever:
    case Mode::kCommandLimits:
      break;
  }
  std::cout.flush();
  return std::cout ? 0 : 1;
}
