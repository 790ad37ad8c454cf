// Seed derivation shared by the fitting module: streams keyed by (seed, k) so results do not
// depend on thread count or scheduling.
#pragma once

#include <cstdint>

namespace roughgas::fitting {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Seed of stream k under master seed `seed`; never 0 (seed 0 is not distinct for some GSL
// generators).
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t k) {
  const std::uint64_t h = splitmix64(splitmix64(seed) ^ splitmix64(k + 0x632BE59BD9B4E019ULL));
  return h == 0 ? 0x2545F4914F6CDD1DULL : h;
}

}  // namespace roughgas::fitting
