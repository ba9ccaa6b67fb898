// SPDX-License-Identifier: Apache-2.0
// vsa_table_gen: writes the firmware's spring table (C++ source) from an actuator config.
//   vsa_table_gen --config FILE --out FILE.cpp [--n-w N] [--n-x N] [--n-s N]
// A bad config is refused with the reader's message on stderr and exit status 2.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "vsa/config_yaml/config_file.h"
#include "vsa/table_gen/spring_table_builder.h"

namespace {

constexpr const char* kUsage =
    "usage: vsa_table_gen --config FILE --out FILE.cpp [--n-w N] [--n-x N] [--n-s N]\n";

int Fail(const std::string& message) {
  std::cerr << "vsa_table_gen: error: " << message << "\n" << kUsage;
  return 2;
}

bool ParseCount(const std::string& text, int* value) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 4 || v > 4096) return false;
  *value = static_cast<int>(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  std::string out_path;
  vsa::SpringTableGrid grid;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (i + 1 >= argc) return Fail("option " + arg + " needs a value");
    const std::string value = argv[++i];
    if (arg == "--config") {
      config_path = value;
    } else if (arg == "--out") {
      out_path = value;
    } else if (arg == "--n-w" || arg == "--n-x" || arg == "--n-s") {
      int* target = arg == "--n-w" ? &grid.n_w : arg == "--n-x" ? &grid.n_X : &grid.n_S;
      if (!ParseCount(value, target)) {
        return Fail(arg + ": expected an integer in [4, 4096], got '" + value + "'");
      }
    } else {
      return Fail("unknown option " + arg + ": allowed: --config, --out, --n-w, --n-x, --n-s");
    }
  }
  if (config_path.empty()) return Fail("missing --config FILE");
  if (out_path.empty()) return Fail("missing --out FILE.cpp");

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
