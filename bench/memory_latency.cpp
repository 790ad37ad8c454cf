// What limits the engine at large N: the latency of one random access into a working set
// of a given size, alone (a serial chain, as when each load needs the previous one) and
// with 8 independent chains in flight (what prefetching the next event can reach).
// Usage: memory_latency
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

namespace {

struct alignas(64) Line {
  std::uint64_t next;
  std::uint64_t pad[7];
};

double ns_per_load(const std::vector<Line>& ring, int chains, std::uint64_t steps) {
  std::vector<std::uint64_t> at(static_cast<std::size_t>(chains));
  for (int c = 0; c < chains; ++c) at[static_cast<std::size_t>(c)] = ring.size() / chains * c;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t s = 0; s < steps / chains; ++s)
    for (auto& a : at) a = ring[a].next;
  const auto t1 = std::chrono::steady_clock::now();
  std::uint64_t sink = 0;
  for (auto a : at) sink ^= a;
  if (sink == ~0ull) std::puts("");  // keeps the chase alive
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(steps);
}

}  // namespace

int main() {
  std::printf("%10s %14s %14s\n", "set (MB)", "serial ns/ld", "8 chains ns/ld");
  for (std::size_t mb : {1, 4, 16, 64, 256}) {
    const std::size_t n = mb * 1024 * 1024 / sizeof(Line);
    std::vector<std::uint64_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(1));
    std::vector<Line> ring(n);
    for (std::size_t k = 0; k < n; ++k) ring[order[k]].next = order[(k + 1) % n];
    const std::uint64_t steps = 4000000;
    std::printf("%10zu %14.1f %14.1f\n", mb, ns_per_load(ring, 1, steps),
                ns_per_load(ring, 8, steps));
  }
  return 0;
}
