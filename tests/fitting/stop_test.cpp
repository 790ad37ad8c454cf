// The fits and the bootstrap end promptly when their stop flag is raised
// (observe.bins = 100000, the allowed maximum, made one fit take minutes), and an unraised
// flag changes nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "fitting/bootstrap.hpp"
#include "fitting/gennorm_fit.hpp"
#include "synth.hpp"

namespace rf = roughgas::fitting;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::vector<double> big_histogram() {
  auto rng = rf::test::make_rng(3, 0);
  return rf::test::histogram(rf::test::draw(rng.get(), 1.5, 200000), -8, 8, 100000);
}

TEST(FitStop, AHundredThousandBinFitEndsWhenAsked) {
  const auto c = big_histogram();
  std::atomic<bool> stop{false};
  rf::GennormFitOptions o;
  o.stop = &stop;
  std::jthread raiser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    stop = true;
  });
  const auto t0 = Clock::now();
  const auto f = rf::fit_gennorm(c, -8, 8, o);
  EXPECT_LT(seconds_since(t0), 1.5);
  EXPECT_TRUE(f.interrupted);
  EXPECT_FALSE(f.converged);
  EXPECT_EQ(f.message, "interrupted");
  // Raised before: nothing is evaluated; the range scan and the toys stop too.
  EXPECT_TRUE(rf::fit_gennorm(c, -8, 8, o).interrupted);
  EXPECT_TRUE(
      rf::alpha_vs_fit_range(rf::HistogramView{c, -8, 8}, rf::kDefaultFitRanges, o).interrupted);
  rf::PaperFitOptions po;
  po.stop = &stop;
  EXPECT_TRUE(rf::fit_paper_least_squares(rf::HistogramView{c, -8, 8}, po).interrupted);
  rf::UnbinnedFitOptions uo;
  uo.stop = &stop;
  EXPECT_TRUE(rf::fit_gennorm_unbinned(std::vector<double>{0.1, -0.3, 1.2, 0.7}, uo).interrupted);
}

TEST(FitStop, AnUnraisedFlagChangesNothing) {
  auto rng = rf::test::make_rng(4, 0);
  const auto c = rf::test::histogram(rf::test::draw(rng.get(), 1.2, 20000), -6, 6, 60);
  std::atomic<bool> stop{false};
  rf::GennormFitOptions o;
  o.stop = &stop;
  const auto a = rf::fit_gennorm(c, -6, 6), b = rf::fit_gennorm(c, -6, 6, o);
  EXPECT_TRUE(a.converged);
  EXPECT_FALSE(b.interrupted);
  EXPECT_EQ(a.alpha, b.alpha);
  EXPECT_EQ(a.sigma, b.sigma);
  EXPECT_EQ(a.alpha_error, b.alpha_error);
}

TEST(FitStop, TheBootstrapSkipsTheRemainingResamples) {
  std::atomic<bool> stop{false};
  std::atomic<int> calls{0};
  const rf::ReplicaStatistic slow = [&](std::span<const int> m) {
    if (++calls == 20) stop = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return static_cast<double>(m[0]);
  };
  const auto t0 = Clock::now();
  const auto b = rf::bootstrap(8, slow, 100000, 1, 2, &stop);
  EXPECT_LT(seconds_since(t0), 1.0);
  EXPECT_TRUE(b.interrupted);
  EXPECT_FALSE(b.ok);
  EXPECT_EQ(b.note, "interrupted");
  EXPECT_LT(calls.load(), 30);
  // Unraised: the same result as without a flag.
  std::atomic<bool> never{false};
  const rf::ReplicaStatistic mean = [](std::span<const int> m) {
    double s = 0;
    for (std::size_t i = 0; i < m.size(); ++i) s += m[i] * static_cast<double>(i);
    return s;
  };
  const auto x = rf::bootstrap(8, mean, 199, 7, 2), y = rf::bootstrap(8, mean, 199, 7, 2, &never);
  EXPECT_EQ(x.resamples, y.resamples);
  EXPECT_EQ(x.standard_error, y.standard_error);
  EXPECT_FALSE(y.interrupted);
}

}  // namespace
