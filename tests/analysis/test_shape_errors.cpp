// Errors of shape observables (fitted alpha, kurtosis) from (replica, time-block) units, with a
// replica-jackknife floor: on synthetic generalized-normal data whose answer is known.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/distribution_fits.hpp"
#include "analysis/estimates.hpp"
#include "scene/parser.hpp"
#include "tests/fitting/synth.hpp"

namespace {

using namespace roughgas;
namespace ft = roughgas::fitting::test;

Scene shape_scene() {
  return parse_scene_string(R"(
[system]
N = 256
area_fraction = 0.34
[collision]
r = 0.5
r_t = 1.0
[driving.rotational]
f_dr = 100.0
T_dr = 1.0
[run]
replicas = 8
seed = 5
[observe]
histograms = ["omega"]
bins = 60
range = 6.0
)");
}

// One replica: `blocks` time blocks of `per_block` unit-variance samples of shape alpha.
ReplicaResult replica(gsl_rng* rng, double alpha, int blocks, int per_block) {
  ReplicaResult r;
  r.series.resize(2);
  r.h_omega.emplace(-6.0, 6.0, 60);
  for (int b = 0; b < blocks; ++b) {
    ShapeBlock block;
    block.h_omega.emplace(-6.0, 6.0, 60);
    for (double x : ft::draw(rng, alpha, static_cast<std::size_t>(per_block))) {
      block.omega_scaled.add(x);
      block.h_omega->add(x);
      r.omega_scaled.add(x);
      r.h_omega->add(x);
    }
    r.shape_blocks.push_back(std::move(block));
  }
  return r;
}

analysis::Summary analyse(const std::vector<ReplicaResult>& results, int threads = 1) {
  analysis::Summary s;
  s.seed = 5;
  analysis::AnalysisOptions o;
  o.bootstrap_resamples = 200;
  o.toys = 0;
  o.threads = threads;
  analysis::add_distribution_fits(shape_scene(), results, o, s);
  return s;
}

// Independent blocks: the unit bootstrap and the replica jackknife estimate the same error;
// the unit bootstrap (64 units) is the more precise, and is what the error mostly is.
TEST(ShapeErrors, IndependentBlocksGiveTheUnitErrorAndTheReplicaJackknifeAgrees) {
  auto rng = ft::make_rng(11, 0);
  std::vector<ReplicaResult> results;
  for (int i = 0; i < 8; ++i) results.push_back(replica(rng.get(), 1.6, 8, 1500));
  const auto s = analyse(results);
  for (const char* key : {"alpha_omega", "kurtosis_omega"}) {
    const auto* o = s.find(key);
    ASSERT_NE(o, nullptr) << key;
    ASSERT_TRUE(o->error && o->shape_error) << key;
    const auto& e = *o->shape_error;
    EXPECT_EQ(e.units, 64) << key;
    EXPECT_EQ(e.replicas, 8) << key;
    ASSERT_TRUE(e.se_replicas) << key;
    // 7 degrees of freedom in the jackknife: within a factor 2 of the unit error.
    EXPECT_GT(*e.se_replicas / e.se_units, 0.5) << key;
    EXPECT_LT(*e.se_replicas / e.se_units, 2.0) << key;
    EXPECT_DOUBLE_EQ(*o->error, std::max(e.se_units, *e.se_replicas)) << key;
    EXPECT_NE(o->method.find("(replica, time-block) units"), std::string::npos) << o->method;
  }
  // The error of alpha for 96000 samples of alpha = 1.6 (Fisher information ~ 0.01 / sqrt(n)
  // scale): the unit bootstrap must be of that size, not a tenth or ten times it.
  const auto* a = s.find("alpha_omega");
  EXPECT_GT(a->shape_error->se_units, 0.003);
  EXPECT_LT(a->shape_error->se_units, 0.03);
  EXPECT_NEAR(a->value, 1.6, 5 * *a->error);
}

// Blocks of one replica share its shape (a replica-level effect: e.g. a slow mode longer than
// a block). Resampling blocks then misses most of the scatter; the replica jackknife sees it
// and sets the error, which matches the scatter of the replica shapes.
TEST(ShapeErrors, CorrelatedBlocksAreCaughtByTheReplicaFloor) {
  auto rng = ft::make_rng(12, 0);
  std::vector<ReplicaResult> results;
  std::vector<double> alphas;
  for (int i = 0; i < 8; ++i) {
    const double alpha = 1.6 + 0.08 * (i % 2 ? 1 : -1) * (1 + i / 2) / 2.5;
    alphas.push_back(alpha);
    results.push_back(replica(rng.get(), alpha, 8, 1500));
  }
  const auto spread = ft::summarise(alphas).sd / std::sqrt(8.0);
  const auto s = analyse(results);
  const auto* a = s.find("alpha_omega");
  ASSERT_TRUE(a && a->error && a->shape_error && a->shape_error->se_replicas);
  EXPECT_GT(*a->shape_error->se_replicas, 2.0 * a->shape_error->se_units);
  EXPECT_DOUBLE_EQ(*a->error, *a->shape_error->se_replicas);
  EXPECT_GT(*a->error, 0.6 * spread);
  EXPECT_LT(*a->error, 1.6 * spread);
  const auto* k = s.find("kurtosis_omega");
  ASSERT_TRUE(k && k->error && k->shape_error && k->shape_error->se_replicas);
  EXPECT_GT(*k->shape_error->se_replicas, 2.0 * k->shape_error->se_units);
}

// Without time blocks (results from before they were kept) the units are the replicas.
TEST(ShapeErrors, WithoutBlocksTheReplicasAreTheUnits) {
  auto rng = ft::make_rng(13, 0);
  std::vector<ReplicaResult> results;
  for (int i = 0; i < 8; ++i) {
    results.push_back(replica(rng.get(), 1.6, 4, 3000));
    results.back().shape_blocks.clear();
  }
  const auto s = analyse(results);
  const auto* a = s.find("alpha_omega");
  ASSERT_TRUE(a && a->error && a->shape_error);
  EXPECT_EQ(a->shape_error->units, 8);
  EXPECT_FALSE(a->shape_error->se_replicas);
  EXPECT_NE(a->method.find("bootstrap resamples of 8 replicas"), std::string::npos) << a->method;
}

// The same bits for any thread count (resamples keyed by their index, units merged in order).
TEST(ShapeErrors, SameBitsForOneAndThreeThreads) {
  auto rng = ft::make_rng(15, 0);
  std::vector<ReplicaResult> results;
  for (int i = 0; i < 4; ++i) results.push_back(replica(rng.get(), 1.6, 8, 800));
  const auto a = analyse(results, 1), b = analyse(results, 3);
  for (const char* key : {"alpha_omega", "kurtosis_omega"}) {
    ASSERT_TRUE(a.find(key) && b.find(key) && a.find(key)->error && b.find(key)->error) << key;
    EXPECT_EQ(*a.find(key)->error, *b.find(key)->error) << key;
    EXPECT_EQ(a.find(key)->shape_error->se_units, b.find(key)->shape_error->se_units) << key;
    EXPECT_EQ(a.find(key)->value, b.find(key)->value) << key;
  }
}

TEST(ShapeErrors, AlphaCarriesBothErrorsInOneText) {
  EXPECT_EQ(analysis::text_with_systematic(1.5350, 0.0021, 0.0921, 1), "1.535(2)(92)");
  EXPECT_EQ(analysis::text_with_systematic(1.92, 0.06, 0.031, 2), "1.92(6)(3)");
  EXPECT_EQ(analysis::text_with_systematic(12.34, 1.46, 0.8, 2), "12.3(1.5)(0.8)");
  EXPECT_EQ(analysis::text_with_systematic(12345, 560, 1234, 2), "12300(600)(1200)");
  EXPECT_EQ(analysis::text_with_systematic(1.5, NAN, 0.1, 2), "");
  auto rng = ft::make_rng(14, 0);
  std::vector<ReplicaResult> results;
  for (int i = 0; i < 4; ++i) results.push_back(replica(rng.get(), 1.6, 8, 1000));
  const auto s = analyse(results);
  const auto* a = s.find("alpha_omega");
  ASSERT_TRUE(a && a->text_with_systematic && a->systematic_fit_range);
  EXPECT_EQ(a->text_with_systematic->rfind(a->text, 0), 0u) << *a->text_with_systematic;
  EXPECT_GT(a->text_with_systematic->size(), a->text.size() + 2);
}

}  // namespace
