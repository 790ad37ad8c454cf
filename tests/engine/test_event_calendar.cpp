// The calendar queue against a reference ordered set: the pop order must be the exact
// (t, id) order whatever the time distribution does (bursts, heavy tails, a time scale
// that grows by orders of magnitude as in free cooling, long empty stretches).
#include "engine/event_calendar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace roughgas::engine {
namespace {

using Key = std::tuple<double, std::int32_t, std::uint32_t>;
Key key(const Event& e) {
  return {e.t, e.id, e.tag};
}

// Causal use, as in the engine: every pushed time is >= the last popped one. `delay(rng, now)`
// draws the time to a new event; `pushes` per pop on average keeps the size near `live`.
std::uint64_t run_against_reference(std::size_t n, int steps,
                                    const std::function<double(std::mt19937_64&, double)>& delay,
                                    std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  EventCalendar cal;
  cal.reset(n);
  std::multiset<Key> ref;
  std::uint32_t serial = 0;
  auto push = [&](double now) {
    const Event e{now + delay(rng, now), static_cast<std::int32_t>(serial % (1u << 30)), serial};
    ++serial;
    cal.push(e);
    ref.insert(key(e));
  };
  std::vector<Event> start;
  for (std::size_t k = 0; k < n; ++k) {
    start.push_back(Event{delay(rng, 0.0), static_cast<std::int32_t>(serial), serial});
    ++serial;
    ref.insert(key(start.back()));
  }
  cal.rebuild(start);
  double now = 0;
  std::uniform_int_distribution<int> fan(0, 2);  // 0, 1 or 2 new entries per pop
  for (int s = 0; s < steps; ++s) {
    EXPECT_EQ(cal.size(), ref.size());
    const Event* top = cal.top();
    if (ref.empty()) {
      EXPECT_EQ(top, nullptr);
      push(now);
      continue;
    }
    if (top == nullptr || key(*top) != *ref.begin()) {
      ADD_FAILURE() << "wrong order at step " << s;
      return cal.retunes();
    }
    now = top->t;
    cal.pop();
    ref.erase(ref.begin());
    const int k = ref.size() < n ? 1 + fan(rng) : fan(rng);
    for (int m = 0; m < k; ++m) push(now);
  }
  std::size_t seen = 0;
  cal.for_each([&](const Event& e) {
    ++seen;
    EXPECT_TRUE(ref.count(key(e)) > 0);
  });
  EXPECT_EQ(seen, ref.size());
  return cal.retunes();
}

TEST(EventCalendar, ExponentialDelaysPopInExactOrder) {
  run_against_reference(
      5000, 60000,
      [](std::mt19937_64& g, double) { return std::exponential_distribution<double>(1.0)(g); }, 1);
}

TEST(EventCalendar, HeavyTailsAndTiesPopInExactOrder) {
  // Pareto tail (entries far beyond the window), and a quarter of the events due "now"
  // or at a few repeated instants (equal times: order by id).
  run_against_reference(
      3000, 60000,
      [](std::mt19937_64& g, double now) {
        const double u = std::uniform_real_distribution<double>(0, 1)(g);
        if (u < 0.15) return 0.0;
        if (u < 0.25) return std::ceil(now) + 1.0 - now;
        return 0.01 * std::pow(1.0 - u, -1.5);
      },
      2);
}

TEST(EventCalendar, GrowingAndShrinkingTimeScalePopsInExactOrder) {
  // Free cooling stretches the time scale by orders of magnitude; heating shrinks it.
  const auto widened = run_against_reference(
      2000, 80000,
      [](std::mt19937_64& g, double now) {
        return (1.0 + 0.2 * now) * std::exponential_distribution<double>(1.0)(g);
      },
      3);
  EXPECT_GE(widened, 3u);  // the window had to follow the time scale
  run_against_reference(
      2000, 80000,
      [](std::mt19937_64& g, double now) {
        return std::exp(-now) * std::exponential_distribution<double>(1.0)(g);
      },
      4);
}

TEST(EventCalendar, ClustersInsideOneSubBucketPopInExactOrder) {
  // Half the events within a few ulps to 1e-9 of "now": hundreds of entries share one
  // sub-bucket of the bucket sort (its std::sort path) or differ only in the last bits.
  run_against_reference(
      4000, 60000,
      [](std::mt19937_64& g, double now) {
        const double u = std::uniform_real_distribution<double>(0, 1)(g);
        if (u < 0.25) return std::nextafter(now, 1e300) - now + 1e-15 * std::floor(8 * u);
        if (u < 0.5) return 1e-9 * std::floor(16 * u);
        return std::exponential_distribution<double>(1.0)(g);
      },
      6);
}

TEST(EventCalendar, EmptiesAndRefills) {
  run_against_reference(
      1, 5000,
      [](std::mt19937_64& g, double) { return std::exponential_distribution<double>(1e-3)(g); }, 5);
}

TEST(EventCalendar, AheadAreTheNextEntriesInPopOrder) {
  EventCalendar cal;
  cal.reset(100);
  std::vector<Event> ev;
  for (int k = 0; k < 100; ++k) ev.push_back(Event{1.0 + 0.01 * k, k, 0});
  cal.rebuild(ev);
  ASSERT_NE(cal.top(), nullptr);
  EXPECT_EQ(cal.top()->id, 0);
  cal.pop();
  const auto up = cal.ahead(3);
  ASSERT_EQ(up.size(), 3u);
  EXPECT_EQ(up[0].id, 1);
  EXPECT_EQ(up[1].id, 2);
  EXPECT_EQ(up[2].id, 3);
}

}  // namespace
}  // namespace roughgas::engine
