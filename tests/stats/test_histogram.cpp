#include "stats/histogram.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

namespace roughgas::stats {
namespace {

TEST(Histogram, Construction) {
  EXPECT_THROW(Histogram(1.0, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(Histogram(2.0, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(Histogram(0.0, 1.0, 0), std::invalid_argument);
  EXPECT_THROW(Histogram(0.0, std::numeric_limits<double>::infinity(), 3), std::invalid_argument);
  const Histogram h(-8.0, 8.0, 200);
  EXPECT_EQ(h.bins(), 200u);
  const auto e = h.edges();
  ASSERT_EQ(e.size(), 201u);
  EXPECT_EQ(e.front(), -8.0);
  EXPECT_EQ(e.back(), 8.0);
  for (std::size_t i = 0; i + 1 < e.size(); ++i) EXPECT_LT(e[i], e[i + 1]);
  EXPECT_EQ(h.bin_lo(100), 0.0);
  EXPECT_DOUBLE_EQ(h.bin_width(), 0.08);
}

TEST(Histogram, OutOfRangeAndNaNAreCounted) {
  Histogram h(0.0, 1.0, 4);
  h.add(-1e-300);
  h.add(-std::numeric_limits<double>::infinity());
  h.add(1.0);  // hi is excluded
  h.add(std::numeric_limits<double>::infinity());
  h.add(std::nan(""));
  h.add(0.0);  // lo is included
  h.add(std::nextafter(1.0, 0.0));
  EXPECT_EQ(h.underflow(), 2u);
  EXPECT_EQ(h.overflow(), 2u);
  EXPECT_EQ(h.nan(), 1u);
  EXPECT_EQ(h.count(0), 1u);
  EXPECT_EQ(h.count(3), 1u);
  EXPECT_EQ(h.in_range(), 2u);
  EXPECT_EQ(h.total(), 7u);
}

// Membership agrees exactly with bin_lo(), also at awkward edges.
TEST(Histogram, EdgesAreExact) {
  for (const auto& [lo, hi, bins] : {std::tuple{-8.0, 8.0, 200}, std::tuple{0.1, 0.7, 3},
                                     std::tuple{-1.0 / 3.0, 2.0 / 7.0, 49}}) {
    Histogram h(lo, hi, bins);
    for (std::size_t i = 0; i < h.bins(); ++i) {
      Histogram g(lo, hi, bins);
      g.add(h.bin_lo(i));
      EXPECT_EQ(g.count(i), 1u) << i;
      Histogram below(lo, hi, bins);
      below.add(std::nextafter(h.bin_hi(i), lo));
      EXPECT_EQ(below.count(i), 1u) << i;
    }
  }
}

TEST(Histogram, MergeEqualsFillingWithUnion) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> g(0.0, 3.0);
  Histogram all(-8.0, 8.0, 200);
  std::vector<Histogram> parts(8, Histogram(-8.0, 8.0, 200));
  for (int i = 0; i < 80'000; ++i) {
    const double x = i % 1000 == 0 ? std::nan("") : g(rng);
    all.add(x);
    parts[static_cast<std::size_t>(i) % parts.size()].add(x);
  }
  Histogram merged(-8.0, 8.0, 200);
  for (const auto& p : parts) merged.merge(p);
  EXPECT_EQ(merged, all);
  EXPECT_EQ(merged.total(), 80'000u);
  EXPECT_GT(merged.underflow(), 0u);
  EXPECT_GT(merged.overflow(), 0u);
  EXPECT_EQ(merged.nan(), 80u);
}

TEST(Histogram, MismatchedEdgesThrow) {
  Histogram a(-8.0, 8.0, 200);
  EXPECT_THROW(a.merge(Histogram(-8.0, 8.0, 100)), std::invalid_argument);
  EXPECT_THROW(a.merge(Histogram(-8.0, std::nextafter(8.0, 9.0), 200)), std::invalid_argument);
  EXPECT_THROW(a.merge(Histogram(-7.0, 8.0, 200)), std::invalid_argument);
  EXPECT_EQ(a.total(), 0u);
}

TEST(Histogram, FromCountsRoundTrip) {
  Histogram h(0.0, 2.0, 5);
  for (double x : {-1.0, 0.1, 0.5, 1.9, 3.0}) h.add(x);
  h.add(std::nan(""));
  const Histogram r =
      Histogram::from_counts(h.lo(), h.hi(), h.counts(), h.underflow(), h.overflow(), h.nan());
  EXPECT_EQ(r, h);
  EXPECT_THROW(Histogram::from_counts(0.0, 1.0, {}, 0, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace roughgas::stats
