// SPDX-License-Identifier: Apache-2.0
// vsa_table_gen: writes the firmware's spring table from an actuator config: as C++ source (the
// compiled-in table, at build time) and/or as a table file for vsa_firmware --spring-table
// (vsa/app/spring_table_file.h), both from the one builder.
//   vsa_table_gen --config FILE [--out FILE.cpp] [--table-out FILE] [--n-w N] [--n-x N] [--n-s N]
//                 [--stiffness-factor C --roller-offset-m O [--fit-rms R] [--fit-points N]]
//   vsa_table_gen --config FILE --eval POINTS|- [--stiffness-factor C] [--roller-offset-m O]
// With a correction (vsa calibrate spring's fit) --table-out writes an identified table (origin 2,
// file version 2): the elastica of E scaled by C evaluated at x_r + O, the stress limit on the
// safe side (docs/calibration-spring.md). --eval prints the elastica (nominal, or corrected) at
// each "delta_rad x_r_m" line of POINTS as CSV, without the envelope's limits: the fit's model.
// A bad config is refused with the reader's message on stderr and exit status 2.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "vsa/app/spring_table_file.h"
#include "vsa/config_yaml/config_file.h"
#include "vsa/sim/elastica_spring_model.h"
#include "vsa/table_gen/spring_table_builder.h"

namespace {

int Fail(const std::string& message, const std::string& usage) {
  std::cerr << "vsa_table_gen: error: " << message << "\n" << usage;
  return 2;
}

// Writes beside the target and renames, so a failed run never leaves half a table behind. Same
// bytes as before (an edit elsewhere in the config): the file, and its dependents, are left alone;
// the build's custom command is restat'ed, so nothing downstream rebuilds.
int WriteIfChanged(const std::string& path, const std::string& bytes) {
  const std::filesystem::path out(path);
  {
    std::ifstream old(out, std::ios::binary);
    std::ostringstream previous;
    if (old && previous << old.rdbuf() && previous.str() == bytes) return 0;
  }
  std::error_code ec;
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path(), ec);
  const std::filesystem::path tmp = out.string() + ".tmp";
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    file << bytes;
    if (!file) {
      std::cerr << "vsa_table_gen: error: cannot write " << tmp << "\n";
      return 1;
    }
  }
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::cerr << "vsa_table_gen: error: cannot rename " << tmp << " to " << out << ": " << ec.message() << "\n";
    return 1;
  }
  return 0;
}

// CLI11 runs the check on the text before converting it; its message reads "--flag: <this>".
CLI::Validator GridCount() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const long v = std::strtol(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || v < 4 || v > 4096) {
          return "expected an integer in [4, 4096], got '" + text + "'";
        }
        return {};
      },
      "");
}

// The elastica of `params` at x_r + o, times c, at each "delta_rad x_r_m" line of `in`: CSV on stdout.
int Evaluate(std::istream& in, const std::string& name, const vsa::SpringParams& params,
             const vsa::SpringCorrection& corr) {
  const vsa::SpringParams p = vsa::CorrectedSpringParams(params, corr);
  const vsa::ElasticaSpringModel model(p);
  std::printf("delta_rad,x_r_m,tau_Nm,k_Nm_per_rad,delta_max_rad,valid\n");
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    double delta = 0.0;
    double x_r = 0.0;
    std::string extra;
    if (!(fields >> delta >> x_r) || (fields >> extra) || !std::isfinite(delta) || !std::isfinite(x_r) ||
        !(x_r > 0.0)) {
      std::cerr << "vsa_table_gen: error: --eval " << name << ":" << number << ": '" << line
                << "': expected two numbers, delta_rad and x_r_m > 0\n";
      return 2;
    }
    const double x = x_r + corr.roller_offset_m;
    const vsa::ElasticaPoint point = model.Solve(delta, x);
    const double delta_max = model.StressLimitedDelta(x);
    std::printf("%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", delta, x_r, point.solved ? point.state.tau_Nm : 0.0,
                point.solved ? point.state.k_Nm_per_rad : 0.0, delta_max, point.solved ? 1 : 0);
  }
  return 0;
}

// "fit c 1.07720, offset +0.3120 mm, rms 0.21 % over 48 points, on NAME", the identified table's source.
std::string IdentifiedSource(const vsa::SpringCorrection& corr, double rms, int points, const std::string& name) {
  char text[160];
  std::snprintf(text, sizeof text, "fit c %.5f, offset %+.4f mm, rms %.3g %% over %d points, on %s",
                corr.stiffness_factor, 1e3 * corr.roller_offset_m, 100.0 * rms, points, name.c_str());
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  std::string out_path;
  std::string table_out_path;
  vsa::SpringTableGrid grid;
  std::string eval_path;
  std::string check_path;
  vsa::SpringCorrection corr;
  double fit_rms = 0.0;
  int fit_points = 0;
  CLI::App app("vsa_table_gen: writes the firmware's spring table from an actuator config: C++ source "
               "(compiled in) and/or a table file (vsa_firmware --spring-table)",
               "vsa_table_gen");
  app.add_option("--config", config_path, "the actuator config (required)")->type_name("FILE");
  app.add_option("--out", out_path, "the C++ source to write (the compiled-in table)")->type_name("FILE.cpp");
  app.add_option("--table-out", table_out_path,
                 "the table file to write, for vsa_firmware --spring-table (binary, checksummed)")
      ->type_name("FILE");
  app.add_option("--n-w", grid.n_w, "grid points in (|delta|/delta_max)^2 (default " + std::to_string(grid.n_w) + ")")
      ->type_name("N")
      ->check(GridCount());
  app.add_option("--n-x", grid.n_X, "grid points in x_r^2 (default " + std::to_string(grid.n_X) + ")")
      ->type_name("N")
      ->check(GridCount());
  app.add_option("--n-s", grid.n_S, "grid points along S^2 for the arc length (default " + std::to_string(grid.n_S) + ")")
      ->type_name("N")
      ->check(GridCount());
  auto* factor_opt = app.add_option("--stiffness-factor", corr.stiffness_factor,
                                    "identified: the leaves' stiffness over the nominal, c (T = c T_nominal(delta, "
                                    "x_r + o)), in [0.5, 2]")
                         ->type_name("C")
                         ->check(CLI::Range(vsa::kSpringCorrectionFactorMin, vsa::kSpringCorrectionFactorMax));
  auto* offset_opt = app.add_option("--roller-offset-m", corr.roller_offset_m,
                                    "identified: the rollers stand at x_r + O [m], within +-0.002")
                         ->type_name("O")
                         ->check(CLI::Range(-vsa::kSpringCorrectionOffsetMax_m, vsa::kSpringCorrectionOffsetMax_m));
  app.add_option("--fit-rms", fit_rms, "identified: the fit's RMS residual over the largest torque (recorded)")
      ->type_name("R")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--fit-points", fit_points, "identified: the points the fit used (recorded)")
      ->type_name("N")
      ->check(CLI::Range(0, 1000000));
  app.add_option("--eval", eval_path,
                 "print the elastica (corrected, with --stiffness-factor/--roller-offset-m) at each "
                 "\"delta_rad x_r_m\" line of POINTS ('-': stdin) as CSV, and nothing else")
      ->type_name("POINTS");
  app.add_option("--check", check_path,
                 "load a table file as vsa_firmware --spring-table does, against --config: print its origin, "
                 "source and sha256, or the firmware's refusal (exit 2)")
      ->type_name("FILE");
  app.footer("At least one of --out, --table-out, --eval, --check. With --stiffness-factor or --roller-offset-m, "
             "--table-out writes an identified table (file version 2). A bad config is refused with the "
             "reader's message on stderr and exit status 2.");
  app.allow_extras();  // reported below with the allowed options
  const std::string usage = app.help();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << usage;
    return 0;
  } catch (const CLI::ParseError& e) {
    return Fail(e.what(), usage);
  }
  if (!app.remaining().empty()) {
    return Fail("unknown option " + app.remaining().front() +
                    ": allowed: --config, --out, --table-out, --n-w, --n-x, --n-s, --stiffness-factor, "
                    "--roller-offset-m, --fit-rms, --fit-points, --eval, --check",
                usage);
  }
  if (config_path.empty()) return Fail("missing --config FILE", usage);
  const vsa::ConfigLoad load = vsa::LoadActuatorConfig(config_path);
  if (!load.ok) {
    std::cerr << "vsa_table_gen: error: " << load.error << "\n";
    return 2;
  }
  const vsa::SpringParams params = vsa::SpringParamsFromConfig(load.config);
  const bool identified = factor_opt->count() > 0 || offset_opt->count() > 0;
  if (!check_path.empty()) {
    const vsa::app::SpringTableFileLoad file = vsa::app::LoadSpringTableFile(check_path, load.config);
    if (!file.table) {
      std::cerr << "vsa_table_gen: error: " << file.error << "\n";
      return 2;
    }
    std::cout << "spring table " << check_path << ": loads: "
              << vsa::app::SpringTableOriginName(file.table->origin()) << ", from " << file.table->data().source
              << ", sha256 " << file.sha256 << "\n";
    return 0;
  }
  if (!eval_path.empty()) {
    if (!out_path.empty() || !table_out_path.empty()) return Fail("--eval prints only: no --out, --table-out", usage);
    if (eval_path == "-") return Evaluate(std::cin, "stdin", params, corr);
    std::ifstream points(eval_path);
    if (!points) return Fail("--eval " + eval_path + ": cannot read it", usage);
    return Evaluate(points, eval_path, params, corr);
  }
  if (out_path.empty() && table_out_path.empty()) return Fail("missing --out FILE.cpp or --table-out FILE", usage);
  if (identified && (!out_path.empty() || table_out_path.empty())) {
    return Fail("--stiffness-factor/--roller-offset-m: an identified table is written as a file (--table-out "
                "FILE), not compiled in (--out)",
                usage);
  }
  if (!table_out_path.empty() && (grid.n_w > vsa::app::kSpringTableMaxNW || grid.n_X > vsa::app::kSpringTableMaxNX ||
                                  grid.n_S > vsa::app::kSpringTableMaxNS)) {
    return Fail("--table-out: the firmware loads at most " + std::to_string(vsa::app::kSpringTableMaxNW) +
                    " nodes along w (--n-w), " + std::to_string(vsa::app::kSpringTableMaxNX) + " along X (--n-x), " +
                    std::to_string(vsa::app::kSpringTableMaxNS) + " along S (--n-s)",
                usage);
  }
  const std::string name = std::filesystem::path(config_path).filename().string();
  const std::string source = identified ? IdentifiedSource(corr, fit_rms, fit_points, name) : config_path;
  const vsa::SpringTableBuild build = identified ? vsa::BuildIdentifiedSpringTable(params, corr, source, grid)
                                                 : vsa::BuildSpringTable(params, config_path, grid);
  if (!build.table) {
    std::cerr << "vsa_table_gen: error: " << config_path << ": " << build.error << "\n";
    return 2;
  }

  const vsa::SpringTableData& table = build.table->data();
  if (!out_path.empty()) {
    const int rc = WriteIfChanged(out_path, vsa::SpringTableSource(table));
    if (rc != 0) return rc;
  }
  if (!table_out_path.empty()) {
    // The table's source names the config by its file name only: no path of the build machine
    // goes onto the board (the identity and the firmware's messages show it).
    std::string bytes;
    if (!identified) {
      bytes = vsa::app::SpringTableFileBytes(table, vsa::app::SpringTableOrigin::kNominal, name);
    } else {
      vsa::app::SpringTableIdentification id;
      id.base_params_hash = vsa::SpringParamsHash(params);
      id.base_E_Pa = params.E_Pa;
      id.base_sigma_allow_Pa = params.sigma_allow_Pa;
      id.stiffness_factor = corr.stiffness_factor;
      id.roller_offset_m = corr.roller_offset_m;
      id.stress_scale = corr.StressScale();
      id.fit_rms = fit_rms;
      id.fit_points = static_cast<std::uint32_t>(fit_points);
      bytes = vsa::app::SpringTableFileBytes(table, vsa::app::SpringTableOrigin::kIdentified, source, &id);
    }
    const int rc = WriteIfChanged(table_out_path, bytes);
    if (rc != 0) return rc;
  }
  return 0;
}
