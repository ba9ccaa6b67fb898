// SPDX-License-Identifier: Apache-2.0
#include "cli_args.h"

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <map>

namespace vsa::model_cli {

namespace {

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool ParseSweep(const std::string& text, Sweep* sweep) {
  const auto first = text.find(':');
  const auto second = first == std::string::npos ? first : text.find(':', first + 1);
  if (second == std::string::npos || text.find(':', second + 1) != std::string::npos) return false;
  double n = 0.0;
  if (!ParseNumber(text.substr(0, first), &sweep->start) ||
      !ParseNumber(text.substr(first + 1, second - first - 1), &sweep->stop) ||
      !ParseNumber(text.substr(second + 1), &n) || n < 1.0 || n > 1e6 || std::floor(n) != n) {
    return false;
  }
  sweep->n = static_cast<int>(n);
  return true;
}

// The values are kept as text and converted with strtod: CLI11 2.1 converts through long double,
// which can round a 17-digit double one ulp off, and the Python side compares exactly.
struct Given {
  std::map<std::string, std::string> text;
};

// A number option: CLI11 runs the check before storing; its message reads "--flag: <check's text>".
void AddNumber(CLI::App& app, Given& given, const char* name, const char* metavar, const std::string& what) {
  app.add_option_function<std::string>(name, [&given, name](const std::string& v) { given.text[name] = v; },
                                       what)
      ->type_name(metavar)
      ->check(CLI::Validator(
          [what](std::string& v) -> std::string {
            double unused = 0.0;
            return ParseNumber(v, &unused) ? "" : "expected a finite number (" + what + "), got '" + v + "'";
          },
          ""));
}

void AddSweep(CLI::App& app, Given& given, const char* name, const std::string& what) {
  app.add_option_function<std::string>(name, [&given, name](const std::string& v) { given.text[name] = v; },
                                       what)
      ->type_name("START:STOP:N")
      ->check(CLI::Validator(
          [what](std::string& v) -> std::string {
            Sweep unused;
            return ParseSweep(v, &unused) ? ""
                                          : "expected START:STOP:N with finite numbers and an integer N in "
                                            "[1, 1000000] (" + what + "), got '" + v + "'";
          },
          ""));
}

// The command line, described once: parsing and --help both come from here.
void Describe(CLI::App& app, Given& given) {
  app.name("vsa_model");
  app.description(
      "vsa_model: the spring models from the command line.\n"
      "  vsa_model --model small|elastica|table --delta RAD --xr M [--config FILE]\n"
      "      one JSON object: tau, k, phi, F_ax, tau_d, tau_d_eq10, delta_max, valid, reason\n"
      "  vsa_model --model M --xr M --delta-range START:STOP:N [--config FILE]\n"
      "  vsa_model --model M --delta RAD --xr-range START:STOP:N [--config FILE]\n"
      "      CSV sweeps, one row a point (invalid rows: valid=0, zeros)\n"
      "  vsa_model --inverse-k K --delta RAD [--model table|elastica|small] [--config FILE]\n"
      "      the roller position x_r with k(delta, x_r) = K, as JSON\n"
      "  vsa_model --cantilever ALPHA\n"
      "      loaded point of a cantilever with load index alpha = F s^2 / (E I), 0..100\n"
      "  vsa_model --command-limits [--stiffness K] [--config FILE]\n"
      "      what the firmware lets an operator command, as JSON (the controller's own function)");
  app.get_formatter()->column_width(30);
  app.allow_extras();  // unknown options are reported with the allowed ones (see ParseCli)
  app.add_option_function<std::string>(
         "--model", [&given](const std::string& v) { given.text["--model"] = v; },
         "the model: small, elastica or table (default table)")
      ->type_name("M")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            return v == "small" || v == "elastica" || v == "table"
                       ? ""
                       : "unknown model '" + v + "': allowed: small, elastica, table";
          },
          ""));
  AddNumber(app, given, "--delta", "RAD", "a deflection delta [rad]");
  AddNumber(app, given, "--xr", "M", "a roller position x_r [m]");
  app.add_option_function<std::string>(
         "--config", [&given](const std::string& v) { given.text["--config"] = v; }, "an actuator config file")
      ->type_name("FILE");
  AddNumber(app, given, "--cantilever", "ALPHA", "a load index alpha = F s^2 / (E I)");
  AddNumber(app, given, "--inverse-k", "K", "a stiffness k [N m/rad]");
  AddSweep(app, given, "--delta-range", "a deflection sweep START:STOP:N [rad]");
  AddSweep(app, given, "--xr-range", "a roller position sweep START:STOP:N [m]");
  app.add_flag_callback(
      "--command-limits", [&given] { given.text["--command-limits"] = ""; },
      "the operator command limits of the actuator (stiffness, equilibrium, sweep period, torque)");
  AddNumber(app, given, "--stiffness", "K", "--command-limits: the stiffness the torque limit is for [N m/rad]");
  app.footer(
      "Without --config the parameters are those the firmware's table was generated from;\n"
      "--model table refuses a config whose spring parameters differ from them.\n"
      "Bad arguments exit with status 2; an invalid point is not an error (valid: false).");
}

std::string OptionNames(const CLI::App& app) {
  std::string names;
  for (const CLI::Option* option : app.get_options()) names += (names.empty() ? "" : ", ") + option->get_name();
  return names;
}

}  // namespace

std::string CliUsage() {
  Given unused;
  CLI::App app;
  Describe(app, unused);
  return app.help();
}

CliParse ParseCli(int argc, const char* const* argv) {
  CliParse out;
  Given parsed;
  CLI::App app;
  Describe(app, parsed);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    out.ok = true;
    out.options.mode = Mode::kHelp;
    return out;
  } catch (const CLI::ParseError& e) {
    out.error = e.what();
    return out;
  }
  if (!app.remaining().empty()) {
    out.error = "unknown option '" + app.remaining().front() + "': allowed: " + OptionNames(app);
    return out;
  }
  std::map<std::string, std::string>& given = parsed.text;
  const auto what = [&](const char* name) { return app.get_option(name)->get_description(); };
  const auto has = [&](const char* name) { return given.count(name) != 0; };
  const auto number = [&](const char* name, double* value) { return ParseNumber(given[name], value); };
  const auto only = [&](const char* mode, std::initializer_list<const char*> allowed) {
    for (const auto& [name, value] : given) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || name == a;
      if (!ok) {
        out.error = name + " cannot be combined with " + mode;
        return false;
      }
    }
    return true;
  };
  const auto require = [&](const char* name, const char* mode) {
    if (has(name)) return true;
    out.error = std::string("missing ") + name + " (" + what(name) + ") for " + mode;
    return false;
  };

  CliOptions& o = out.options;
  if (given.empty()) {
    out.error = "nothing to do: give --model, --inverse-k, --cantilever or --command-limits (see --help)";
    return out;
  }
  if (has("--model")) o.model = given["--model"];
  if (has("--config")) o.config = given["--config"];

  if (has("--cantilever")) {
    o.mode = Mode::kCantilever;
    out.ok = only("--cantilever", {"--cantilever"}) && number("--cantilever", &o.alpha);
    if (out.ok && !(o.alpha >= 0.0 && o.alpha <= 100.0)) {
      out.error = "--cantilever: the load index must lie in [0, 100], got '" + given["--cantilever"] + "'";
      out.ok = false;
    }
    return out;
  }
  if (has("--command-limits")) {
    o.mode = Mode::kCommandLimits;
    out.ok = only("--command-limits", {"--command-limits", "--stiffness", "--config"}) &&
             (!has("--stiffness") || number("--stiffness", &o.k_Nm_per_rad));
    return out;
  }
  if (has("--inverse-k")) {
    o.mode = Mode::kInverse;
    out.ok = only("--inverse-k", {"--inverse-k", "--delta", "--model", "--config"}) &&
             require("--delta", "--inverse-k") && number("--inverse-k", &o.k_Nm_per_rad) &&
             number("--delta", &o.delta_rad);
    return out;
  }
  if (!require("--model", "a model evaluation")) return out;
  if (has("--delta-range")) {
    o.mode = Mode::kDeltaSweep;
    out.ok = only("--delta-range", {"--delta-range", "--xr", "--model", "--config"}) &&
             require("--xr", "--delta-range") && ParseSweep(given["--delta-range"], &o.delta_sweep) &&
             number("--xr", &o.x_r_m);
    return out;
  }
  if (has("--xr-range")) {
    o.mode = Mode::kXrSweep;
    out.ok = only("--xr-range", {"--xr-range", "--delta", "--model", "--config"}) &&
             require("--delta", "--xr-range") && ParseSweep(given["--xr-range"], &o.x_r_sweep) &&
             number("--delta", &o.delta_rad);
    return out;
  }
  o.mode = Mode::kPoint;
  out.ok = only("--model", {"--model", "--delta", "--xr", "--config"}) && require("--delta", "--model") &&
           require("--xr", "--model") && number("--delta", &o.delta_rad) && number("--xr", &o.x_r_m);
  return out;
}

}  // namespace vsa::model_cli
