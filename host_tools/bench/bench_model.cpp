// SPDX-License-Identifier: Apache-2.0
// vsa_bench_model: what the spring models cost, and how close the table is to the elastica.
//   vsa_bench_model [Google Benchmark flags]        ns per table lookup (T, k, tau_d together),
//                                                   per inverse x_r(k, delta); us per elastica
//   vsa_bench_model --accuracy [--points N] [--seed S]
//       one JSON object: max and RMS relative error of the table against the elastica over N
//       seeded random points of the envelope (T and k, where |T| > 0.1 % of its maximum), and
//       the table's size in bytes. host_tools/vsa bench model runs both and reports the goals.
#include <CLI/CLI.hpp>
#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "vsa/sim/elastica_spring_model.h"
#include "vsa/spring/default_spring_table.h"
#include "vsa/spring/small_spring_model.h"
#include "vsa/spring/spring_table.h"

namespace {

struct Point {
  double delta_rad;
  double x_r_m;
  double k_Nm_per_rad;  // the table's k there: a reachable target for the inverse
};

// The models, and seeded random points of the valid envelope (|delta| < delta_max(x_r)).
struct Bench {
  const vsa::SpringTableData& data = vsa::DefaultSpringTableData();
  vsa::SpringTable table{data};
  vsa::ElasticaSpringModel elastica{data.params};
  vsa::SmallSpringModel small{data.params};
  std::vector<Point> points;

  explicit Bench(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> x_dist(data.params.x_r_min_m, data.params.x_r_max_m);
    std::uniform_real_distribution<double> u_dist(-1.0, 1.0);
    points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double x_r = x_dist(rng);
      const double delta = u_dist(rng) * (1.0 - 1e-7) * elastica.DeltaMax(x_r);
      points.push_back({delta, x_r, table.Evaluate(delta, x_r).k_Nm_per_rad});
    }
  }
};

const Bench& Shared() {
  static const Bench bench(4096, 1);
  return bench;
}

// Through the interface, as the firmware calls it.
void Lookups(benchmark::State& state, const vsa::SpringModel& model) {
  const std::vector<Point>& points = Shared().points;
  std::size_t i = 0;
  for (auto _ : state) {
    const Point& p = points[i++ & (points.size() - 1)];
    const vsa::SpringState s = model.Evaluate(p.delta_rad, p.x_r_m);
    benchmark::DoNotOptimize(s.tau_Nm);
    benchmark::DoNotOptimize(s.k_Nm_per_rad);
    benchmark::DoNotOptimize(s.tau_d_Nm);
  }
}

void Inverses(benchmark::State& state, const vsa::SpringModel& model) {
  const std::vector<Point>& points = Shared().points;
  std::size_t i = 0;
  for (auto _ : state) {
    const Point& p = points[i++ & (points.size() - 1)];
    const vsa::SpringInverse inv = model.InverseStiffness(p.k_Nm_per_rad, p.delta_rad);
    benchmark::DoNotOptimize(inv.x_r_m);
  }
}

void BM_TableLookup(benchmark::State& state) { Lookups(state, Shared().table); }
void BM_TableInverse(benchmark::State& state) { Inverses(state, Shared().table); }
void BM_SmallLookup(benchmark::State& state) { Lookups(state, Shared().small); }
void BM_ElasticaEvaluate(benchmark::State& state) { Lookups(state, Shared().elastica); }
void BM_ElasticaInverse(benchmark::State& state) { Inverses(state, Shared().elastica); }

BENCHMARK(BM_TableLookup)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_TableInverse)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_SmallLookup)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_ElasticaEvaluate)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ElasticaInverse)->Unit(benchmark::kMicrosecond);

struct ErrorStats {
  double max = 0.0;
  double sum_sq = 0.0;
  void Add(double e) {
    max = std::fmax(max, e);
    sum_sq += e * e;
  }
};

int Accuracy(std::size_t n, std::uint64_t seed) {
  const Bench bench(n, seed);
  const vsa::SpringParams& p = bench.data.params;
  const double tau_max_Nm =
      static_cast<double>(p.n_leaves) * p.r_m * p.LeafForceLimit_N(p.x_r_min_m);
  ErrorStats tau;
  ErrorStats k;
  std::size_t compared = 0;
  std::size_t invalid = 0;
  for (const Point& pt : bench.points) {
    const vsa::SpringState e = bench.elastica.Evaluate(pt.delta_rad, pt.x_r_m);
    const vsa::SpringState t = bench.table.Evaluate(pt.delta_rad, pt.x_r_m);
    if (!e.valid || !t.valid) {
      ++invalid;
      continue;
    }
    if (!(std::fabs(e.tau_Nm) > 1e-3 * tau_max_Nm)) continue;
    ++compared;
    tau.Add(std::fabs(t.tau_Nm / e.tau_Nm - 1.0));
    k.Add(std::fabs(t.k_Nm_per_rad / e.k_Nm_per_rad - 1.0));
  }
  const double m = compared > 0 ? static_cast<double>(compared) : 1.0;
  nlohmann::ordered_json json;
  json["points"] = n;
  json["seed"] = seed;
  json["compared"] = compared;
  json["invalid"] = invalid;
  json["tau_threshold_Nm"] = 1e-3 * tau_max_Nm;
  json["tau_max_rel_err"] = tau.max;
  json["tau_rms_rel_err"] = std::sqrt(tau.sum_sq / m);
  json["k_max_rel_err"] = k.max;
  json["k_rms_rel_err"] = std::sqrt(k.sum_sq / m);
  json["table_bytes"] = vsa::SpringTableBytes(bench.data);
  json["grid"] = std::to_string(bench.data.n_w) + "x" + std::to_string(bench.data.n_X);
  json["source"] = bench.data.source;
  std::printf("%s\n", json.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
  return invalid == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  // Our options; everything else is Google Benchmark's (--benchmark_format=json, ...).
  bool accuracy = false;
  std::size_t points = 100000;
  std::uint64_t seed = 1;
  CLI::App app("vsa_bench_model: what the spring models cost, and how close the table is to the elastica",
               "vsa_bench_model");
  app.allow_extras();
  app.add_flag("--accuracy", accuracy, "the table against the elastica (one JSON object) instead of the timings");
  const auto positive = CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
        if (text.empty() || text[0] == '-' || *end != '\0' || v == 0) {
          return "must be a positive integer, got '" + text + "'";
        }
        return {};
      },
      "");
  app.add_option("--points", points, "--accuracy: seeded random points of the envelope (default 100000)")
      ->type_name("N")
      ->check(positive);
  app.add_option("--seed", seed, "--accuracy: the random seed (default 1)")->type_name("S")->check(positive);
  app.footer("Google Benchmark's own flags (--benchmark_filter=..., --benchmark_format=json, ...) pass through.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "vsa_bench_model: error: %s\n", e.what());
    return 2;
  }
  if (accuracy) {
    if (!app.remaining().empty()) {
      std::fprintf(stderr, "vsa_bench_model: error: --accuracy takes --points N and --seed S, got '%s'\n",
                   app.remaining().front().c_str());
      return 2;
    }
    return Accuracy(points, seed);
  }
  // Google Benchmark parses the rest itself.
  std::vector<std::string> rest = app.remaining();
  std::vector<char*> benchmark_argv = {argv[0]};
  for (std::string& arg : rest) benchmark_argv.push_back(arg.data());
  int benchmark_argc = static_cast<int>(benchmark_argv.size());
  benchmark_argv.push_back(nullptr);
  benchmark::Initialize(&benchmark_argc, benchmark_argv.data());
  if (benchmark::ReportUnrecognizedArguments(benchmark_argc, benchmark_argv.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
