// SPDX-License-Identifier: Apache-2.0
// vsa_table_gen: writes the firmware's spring table (C++ source) from an actuator config.
//   vsa_table_gen --config FILE --out FILE.cpp [--n-w N] [--n-x N] [--n-s N]
// A bad config is refused with the reader's message on stderr and exit status 2.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "vsa/config_yaml/config_file.h"
#include "vsa/table_gen/spring_table_builder.h"

namespace {

int Fail(const std::string& message, const std::string& usage) {
  std::cerr << "vsa_table_gen: error: " << message << "\n" << usage;
  return 2;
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

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  std::string out_path;
  vsa::SpringTableGrid grid;
  CLI::App app("vsa_table_gen: writes the firmware's spring table (C++ source) from an actuator config",
               "vsa_table_gen");
  app.add_option("--config", config_path, "the actuator config (required)")->type_name("FILE");
  app.add_option("--out", out_path, "the C++ source to write (required)")->type_name("FILE.cpp");
  app.add_option("--n-w", grid.n_w, "grid points in (|delta|/delta_max)^2 (default " + std::to_string(grid.n_w) + ")")
      ->type_name("N")
      ->check(GridCount());
  app.add_option("--n-x", grid.n_X, "grid points in x_r^2 (default " + std::to_string(grid.n_X) + ")")
      ->type_name("N")
      ->check(GridCount());
  app.add_option("--n-s", grid.n_S, "grid points along S^2 for the arc length (default " + std::to_string(grid.n_S) + ")")
      ->type_name("N")
      ->check(GridCount());
  app.footer("A bad config is refused with the reader's message on stderr and exit status 2.");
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
    return Fail("unknown option " + app.remaining().front() + ": allowed: --config, --out, --n-w, --n-x, --n-s",
                usage);
  }
  if (config_path.empty()) return Fail("missing --config FILE", usage);
  if (out_path.empty()) return Fail("missing --out FILE.cpp", usage);

  const vsa::ConfigLoad load = vsa::LoadActuatorConfig(config_path);
  if (!load.ok) {
    std::cerr << "vsa_table_gen: error: " << load.error << "\n";
    return 2;
  }
  const vsa::SpringParams params = vsa::SpringParamsFromConfig(load.config);
  const vsa::SpringTableBuild build = vsa::BuildSpringTable(params, config_path, grid);
  if (!build.table) {
    std::cerr << "vsa_table_gen: error: " << config_path << ": " << build.error << "\n";
    return 2;
  }

  const std::string source = vsa::SpringTableSource(build.table->data());
  const std::filesystem::path out(out_path);
  {
    // Same table as before (an edit elsewhere in the config): leave the file, and its dependents,
    // alone. The build's custom command is restat'ed, so nothing downstream rebuilds.
    std::ifstream old(out);
    std::ostringstream previous;
    if (old && previous << old.rdbuf() && previous.str() == source) return 0;
  }
  // Write beside the target and rename, so a failed run never leaves half a table behind.
  std::error_code ec;
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path(), ec);
  const std::filesystem::path tmp = out.string() + ".tmp";
  {
    std::ofstream file(tmp, std::ios::trunc);
    file << source;
    if (!file) {
      std::cerr << "vsa_table_gen: error: cannot write " << tmp << "\n";
      return 1;
    }
  }
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::cerr << "vsa_table_gen: error: cannot rename " << tmp << " to " << out << ": "
              << ec.message() << "\n";
    return 1;
  }
  return 0;
}
