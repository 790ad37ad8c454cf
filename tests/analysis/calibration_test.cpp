// Calibration of the whole program (label long): are the errors roughgas prints the actual
// scatter of its estimates over independent ensembles? docs/statistics.md#calibration.
//
// K independent ensembles (different seeds) of one scene, at 8 and at 16 replicas; for each
// observable the pull of ensemble k is (x_k - mean of the K estimates) / (error_k sqrt(1 - 1/K)).
// Honest errors give pull SD ~ 1 (a little above with few units: ~1.18 for 7 degrees of
// freedom), 68 % of pulls within +-1 and no |pull| much above 3. The shape observables
// (alpha_omega, alpha_v, kurtosis_omega, kurtosis_v, the Sonine coefficients a2_omega, a2_v)
// must have pull SD within 0.85-1.25 (a3_omega, a3_v: 0.7-1.3) and no
// |pull| > 4. The table is printed and written to calibration.md in the working
// directory (the build directory under ctest).
//
// Environment: ROUGHGAS_CALIBRATION_K (ensembles per size, default 30),
// ROUGHGAS_CALIBRATION_THREADS (default 2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/summarize.hpp"
#include "ensemble/ensemble.hpp"
#include "scene/parser.hpp"

namespace {

using namespace roughgas;

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

// The demo gas at N = 256 (collision rate ~8.7 per particle, f_dr = 100).
Scene calibration_scene(int replicas, std::uint64_t seed) {
  auto scene = parse_scene_string(R"(
[system]
N = 256
area_fraction = 0.34
q = 0.4
[collision]
r = 0.1
r_t = 1.0
[driving.rotational]
f_dr = 100.0
T_dr = 1.0
[run]
equilibrate = 200
sample = 1000
samples = 200
[observe]
histograms = ["omega", "v"]
bins = 200
snapshot = false
)");
  scene.run.replicas = replicas;
  scene.run.seed = seed;
  return scene;
}

struct Entry {
  double value = 0, error = 0, se_units = NAN, se_replicas = NAN;
};

struct Row {
  double sd = 0, coverage = 0, max_abs = 0;
  int n = 0;
};

// Pulls against the mean of the K estimates, corrected for that mean's own scatter.
Row pulls(const std::vector<Entry>& e, double Entry::*err) {
  Row row;
  double mean = 0;
  int K = 0;
  for (const auto& x : e)
    if (std::isfinite(x.*err) && x.*err > 0) mean += x.value, ++K;
  if (K < 2) return row;
  mean /= K;
  const double c = std::sqrt(1.0 - 1.0 / K);
  double ss = 0;
  int within = 0;
  for (const auto& x : e) {
    if (!(std::isfinite(x.*err) && x.*err > 0)) continue;
    const double p = (x.value - mean) / (x.*err * c);
    ss += p * p;
    within += std::abs(p) <= 1.0;
    row.max_abs = std::max(row.max_abs, std::abs(p));
  }
  row.n = K;
  row.sd = std::sqrt(ss / K);
  row.coverage = double(within) / K;
  return row;
}

// a2 = K/3 - 1 has the kurtosis' pulls exactly (a linear map); a3 (sixth moment) its own.
const std::vector<std::string> kKeys = {"T_tr",           "R",          "alpha_v",  "alpha_omega",
                                        "kurtosis_omega", "kurtosis_v", "a2_omega", "a2_v",
                                        "a3_omega",       "a3_v"};
const std::vector<std::string> kShape = {"alpha_v",  "alpha_omega", "kurtosis_omega", "kurtosis_v",
                                         "a2_omega", "a2_v",        "a3_omega",       "a3_v"};

TEST(CalibrationLong, ShapeErrorsAreCalibratedAt8And16Replicas) {
  const int K = env_int("ROUGHGAS_CALIBRATION_K", 30);
  const int threads = env_int("ROUGHGAS_CALIBRATION_THREADS", 2);
  std::ostringstream table;
  table << "| replicas | observable | pull SD | 68 % coverage | max abs(pull) | pull SD, units "
           "only | pull SD, replicas only |\n|---|---|---|---|---|---|---|\n";
  std::map<std::pair<int, std::string>, Row> result;
  for (const int replicas : {8, 16}) {
    std::map<std::string, std::vector<Entry>> data;
    for (int k = 0; k < K; ++k) {
      // Seeds 101.. at 8 replicas, 201.. at 16: all ensembles independent.
      const auto scene = calibration_scene(replicas, (replicas == 8 ? 101 : 201) + k);
      EnsembleOptions eo;
      eo.last = replicas;
      eo.threads = threads;
      const auto run = run_ensemble(scene, eo);
      analysis::AnalysisOptions ao;
      ao.bootstrap_resamples = 200;  // a standard error needs ~200 (its own error ~5 %)
      ao.toys = 0;
      ao.threads = threads;
      const auto s = analysis::summarize(scene, run.results, ao);
      ASSERT_TRUE(s.replica_failures.empty());
      for (const auto& key : kKeys) {
        const auto* o = s.find(key);
        ASSERT_NE(o, nullptr) << key;
        ASSERT_TRUE(o->error) << key << ": " << o->text;
        Entry x{o->value, *o->error};
        if (o->shape_error) {
          x.se_units = o->shape_error->se_units;
          x.se_replicas = o->shape_error->se_replicas.value_or(NAN);
        }
        data[key].push_back(x);
      }
      std::fprintf(stderr, "calibration: %d replicas, ensemble %d/%d: alpha_omega %s\n", replicas,
                   k + 1, K, s.find("alpha_omega")->text.c_str());
    }
    for (const auto& key : kKeys) {
      const auto r = pulls(data[key], &Entry::error);
      result[{replicas, key}] = r;
      char buf[256];
      const auto ru = pulls(data[key], &Entry::se_units);
      const auto rr = pulls(data[key], &Entry::se_replicas);
      const auto opt = [](const Row& x) {
        char b[32];
        std::snprintf(b, sizeof b, x.n ? "%.2f" : "—", x.sd);
        return std::string(b);
      };
      std::snprintf(buf, sizeof buf, "| %d | %s | %.2f | %.2f | %.1f | %s | %s |\n", replicas,
                    key.c_str(), r.sd, r.coverage, r.max_abs, opt(ru).c_str(), opt(rr).c_str());
      table << buf;
    }
  }
  std::printf("%d ensembles per size:\n%s", K, table.str().c_str());
  std::ofstream("calibration.md") << K << " independent ensembles per size\n\n" << table.str();
  for (const int replicas : {8, 16}) {
    for (const auto& key : kKeys) {
      const auto& r = result[{replicas, key}];
      EXPECT_LE(r.max_abs, 4.0) << key << " at " << replicas << " replicas";
    }
    for (const auto& key : kShape) {
      const auto& r = result[{replicas, key}];
      // a3 rests on the sixth moment, whose estimate is heavy-tailed (a few tail events move
      // it), so the SD of 30 of its pulls is less precise than ±0.13: a wider band (measured
      // 0.76-1.21, docs/statistics.md).
      const bool sixth = key.rfind("a3_", 0) == 0;
      EXPECT_GE(r.sd, sixth ? 0.7 : 0.85) << key << " at " << replicas << " replicas";
      EXPECT_LE(r.sd, sixth ? 1.3 : 1.25) << key << " at " << replicas << " replicas";
    }
  }
}

}  // namespace
