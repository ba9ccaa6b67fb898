// SPDX-License-Identifier: Apache-2.0
// vsa_table_gen: writes the firmware's spring table from an actuator config: as C++ source (the
// compiled-in table, at build time) and/or as a table file for vsa_firmware --spring-table
// (vsa/app/spring_table_file.h), both from the one builder.
//   vsa_table_gen --config FILE [--out FILE.cpp] [--table-out FILE] [--n-w N] [--n-x N] [--n-s N]
// A bad config is refused with the reader's message on stderr and exit status 2.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "vsa/app/spring_table_file.h"
#include "vsa/config_yaml/config_file.h"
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

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  std::string out_path;
  std::string table_out_path;
  vsa::SpringTableGrid grid;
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
  app.footer("At least one of --out, --table-out. A bad config is refused with the reader's message on stderr "
             "and exit status 2.");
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
                    ": allowed: --config, --out, --table-out, --n-w, --n-x, --n-s",
                usage);
  }
  if (config_path.empty()) return Fail("missing --config FILE", usage);
  if (out_path.empty() && table_out_path.empty()) return Fail("missing --out FILE.cpp or --table-out FILE", usage);
  if (!table_out_path.empty() && (grid.n_w > vsa::app::kSpringTableMaxNW || grid.n_X > vsa::app::kSpringTableMaxNX ||
                                  grid.n_S > vsa::app::kSpringTableMaxNS)) {
    return Fail("--table-out: the firmware loads at most " + std::to_string(vsa::app::kSpringTableMaxNW) +
                    " nodes along w (--n-w), " + std::to_string(vsa::app::kSpringTableMaxNX) + " along X (--n-x), " +
                    std::to_string(vsa::app::kSpringTableMaxNS) + " along S (--n-s)",
                usage);
  }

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

  const vsa::SpringTableData& table = build.table->data();
  if (!out_path.empty()) {
    const int rc = WriteIfChanged(out_path, vsa::SpringTableSource(table));
    if (rc != 0) return rc;
  }
  if (!table_out_path.empty()) {
    // The table's source names the config by its file name only: no path of the build machine
    // goes onto the board (the identity and the firmware's messages show it).
    const std::string name = std::filesystem::path(config_path).filename().string();
    const int rc = WriteIfChanged(
        table_out_path, vsa::app::SpringTableFileBytes(table, vsa::app::SpringTableOrigin::kNominal, name));
    if (rc != 0) return rc;
  }
  return 0;
}
