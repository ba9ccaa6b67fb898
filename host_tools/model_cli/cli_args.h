// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <string>

namespace vsa::model_cli {

/// START:STOP:N, N points evenly spaced, both ends included (N = 1: START alone).
struct Sweep {
  double start = 0.0;
  double stop = 0.0;
  int n = 0;
  double At(int i) const { return n == 1 ? start : start + (stop - start) * i / (n - 1); }
};

enum class Mode { kHelp, kPoint, kDeltaSweep, kXrSweep, kCantilever, kInverse, kCommandLimits };

/// What the command line asks for; only the fields of `mode` are meaningful.
struct CliOptions {
  Mode mode = Mode::kHelp;
  std::string model = "table";  ///< small | elastica | table
  std::string config;           ///< empty: the parameters the firmware's table was built from
  double delta_rad = 0.0;
  double x_r_m = 0.0;
  double alpha = 0.0;
  double k_Nm_per_rad = 0.0;   ///< --inverse-k, or --stiffness of --command-limits (0: none)
  Sweep delta_sweep;
  Sweep x_r_sweep;
};

/// The options, or a message naming the bad argument and what is allowed.
struct CliParse {
  bool ok = false;
  CliOptions options;
  std::string error;
};

CliParse ParseCli(int argc, const char* const* argv);

/// The --help text.
std::string CliUsage();

}  // namespace vsa::model_cli
