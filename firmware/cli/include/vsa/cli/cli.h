// SPDX-License-Identifier: Apache-2.0
#pragma once

// The command-line vocabulary the Linux programs share (vsa_firmware, vsa_sim_plant,
// vsa_can_drives): CLI11 checks with one wording ("--flag: must be <what is allowed>, got 'x'"),
// and one parse step that turns help, CLI11's errors and unknown options into an outcome.

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace vsa::cli {

/// A number (strtod: CLI11 2.1 is one ulp off on some doubles) that is finite and satisfies `ok`.
inline CLI::Validator Number(std::string allowed, bool (*ok)(double)) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || !ok(v)) return "must be " + allowed + ", got '" + text + "'";
        return {};
      },
      "");
}

/// A whole number in lo..hi, digits only (CLI11 2.1 takes "-3" for an unsigned).
inline CLI::Validator Count(std::uint64_t lo, std::uint64_t hi, std::string allowed) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
        if (text.empty() || text[0] == '-' || text[0] == '+' || *end != '\0' || v < lo || v > hi) {
          return "must be " + allowed + ", got '" + text + "'";
        }
        return {};
      },
      "");
}

inline bool AnyNumber(double) { return true; }
inline bool AboveZero(double v) { return v > 0.0; }
inline bool NotNegative(double v) { return v >= 0.0; }

/// "--a, --b, ...": the options `app` knows, for an error naming an unknown one.
inline std::string OptionNames(const CLI::App& app) {
  std::string names;
  for (const CLI::Option* option : app.get_options()) names += (names.empty() ? "" : ", ") + option->get_name();
  return names;
}

enum class Outcome : std::uint8_t { kRun, kHelp, kError };

/// Parses; on kError `error` says what was wrong and what is allowed. Unknown options (the app
/// allows extras so that they can be named here) are errors listing the known ones.
inline Outcome Parse(CLI::App& app, int argc, const char* const* argv, std::string* error) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    return Outcome::kHelp;
  } catch (const CLI::ParseError& e) {
    *error = e.what();
    return Outcome::kError;
  }
  if (!app.remaining().empty()) {
    *error = "unknown option '" + app.remaining().front() + "' (allowed: " + OptionNames(app) + ")";
    return Outcome::kError;
  }
  return Outcome::kRun;
}

}  // namespace vsa::cli
