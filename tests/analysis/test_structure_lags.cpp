// Time correlations are read per replica at the replica's own lags: each replica's lags are the
// grid times its own mean free time, so reading one replica's curve at another's lags scales
// its decay rate by the ratio of their mean free times.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "analysis/estimates.hpp"
#include "analysis/structure_summary.hpp"
#include "scene/scene.hpp"

namespace roughgas::analysis {
namespace {

ReplicaResult replica_with_exponential_acf(int index, double tau_free, double rate) {
  ReplicaResult r;
  r.index = index;
  auto& a = r.structure.acf.emplace(tau_free);
  const auto& lags = a.lags();
  a.v_ = structure::BinnedSeries(lags.size());
  a.w_ = structure::BinnedSeries(lags.size());
  std::vector<double> c(lags.size());
  for (std::size_t k = 0; k < lags.size(); ++k) c[k] = std::exp(-rate * lags[k]);
  a.v_.add(c);
  a.w_.add(c);
  return r;
}

TEST(StructureLags, EachReplicasDecayIsMeasuredAtItsOwnLags) {
  constexpr double kRate = 2.0;
  // Mean free times 1 and 1.5: same true decay rate, lags 1.5x apart.
  const ReplicaResult a = replica_with_exponential_acf(0, 1.0, kRate);
  const ReplicaResult b = replica_with_exponential_acf(1, 1.5, kRate);
  const std::vector<const ReplicaResult*> ok{&a, &b};
  Scene scene;
  scene.model.N = 100;
  scene.model.area_fraction = 0.1;
  Summary s;
  s.observables["T_tr"] = make_observable(1.0, 0.01, 2, "test");
  s.observables["collision_rate"] = make_observable(1.0, 0.01, 2, "test");
  add_structure(scene, ok, s);
  const Observable* decay = s.find("vacf_decay_rate");
  ASSERT_NE(decay, nullptr);
  EXPECT_NEAR(decay->value, kRate, 1e-9);
  // 1/e time: 1/rate for both replicas.
  const Observable* tau = s.find("spin_decorrelation_time");
  ASSERT_NE(tau, nullptr);
  EXPECT_NEAR(tau->value, 1.0 / kRate, 0.02);
  // The curve's x is the mean of the two replicas' lags.
  const auto& curve = s.structure->curves.at("vacf");
  EXPECT_NEAR(curve.points[1].x, 0.5 * (a.structure.acf->lags()[1] + b.structure.acf->lags()[1]),
              1e-12);
}

}  // namespace
}  // namespace roughgas::analysis
