#pragma once
// Random numbers: counter-based streams (Random123's Philox4x64), keyed by (seed, stream).
// A draw is fixed by (seed, stream, purpose, index, its place in that stream): no generator
// state lives between uses, so a checkpoint holds none and replicas never share a stream.
// Counter = {block, index, purpose, 0}, key = {seed, stream}.
#include <Random123/philox.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <Random123/uniform.hpp>

#include <array>
#include <cstddef>
#include <cstdint>

namespace roughgas::engine {

using Philox = r123::Philox4x64;

// What a stream is for (the counter's third word); `index` then says which one.
enum Purpose : std::uint64_t {
  kPosition = 1,       // the random start (index 0)
  kVelocity = 2,       // initial velocities (index 0)
  kSpin = 3,           // initial spins (index 0)
  kRotKick = 4,        // spin kick k (index k)
  kTrKick = 5,         // velocity kick k (index k)
  kSnapshotPhase = 6,  // the sampling's snapshot instant in interval k (index k; ensemble/)
};

inline Philox::key_type stream_key(std::uint64_t seed, std::uint64_t stream) {
  return {{seed, stream}};
}

// The stream's 32-bit words, eight per Philox block.
struct PhiloxWords {
  Philox::key_type key;
  std::uint64_t purpose, index;
  std::uint64_t block = 0;
  std::array<std::uint32_t, 8> buf{};
  int left = 0;
  std::uint32_t next() {
    if (left == 0) {
      const Philox::ctr_type c = {{block++, index, purpose, 0}};
      const auto r = Philox()(c, key);
      for (std::size_t k = 0; k < 4; ++k) {
        buf[2 * k] = static_cast<std::uint32_t>(r[k]);
        buf[2 * k + 1] = static_cast<std::uint32_t>(r[k] >> 32);
      }
      left = 8;
    }
    return buf[static_cast<std::size_t>(8 - left--)];
  }
};

namespace detail {
inline unsigned long philox_get(void* state) {
  return static_cast<PhiloxWords*>(state)->next();
}
inline double philox_get_double(void* state) {
  return static_cast<PhiloxWords*>(state)->next() * 0x1p-32;  // [0, 1)
}
inline void philox_set(void*, unsigned long) {}  // keyed at construction, never reseeded
// A gsl_rng whose state is a PhiloxWords (the words' owner allocates it, GSL never does).
inline const gsl_rng_type kPhiloxRng = {"roughgas-philox4x64-32", 0xffffffffUL, 0,
                                        sizeof(PhiloxWords),      &philox_set,  &philox_get,
                                        &philox_get_double};
}  // namespace detail

// Gaussian deviates: GSL's ziggurat (one 32-bit word per deviate almost always, no log or
// sincos) fed by a Philox stream. Spin kicks draw N deviates per kick, which made Box-Muller
// the largest single cost of strongly driven scenes. The gsl_rng is a view on this object
// (no allocation).
struct Normals {
  PhiloxWords words;
  gsl_rng rng;
  Normals(Philox::key_type key, std::uint64_t purpose, std::uint64_t index)
      : words{key, purpose, index}, rng{&detail::kPhiloxRng, &words} {}
  Normals(const Normals&) = delete;  // rng points into this object
  Normals& operator=(const Normals&) = delete;
  double next() { return gsl_ran_gaussian_ziggurat(&rng, 1.0); }
};

// Uniform deviates in (0, 1], one per 64-bit word (Random123's u01).
struct Uniforms {
  Philox::key_type key;
  std::uint64_t purpose, index;
  std::uint64_t block = 0;
  std::array<std::uint64_t, 4> buf{};
  int left = 0;
  double next() {
    if (left == 0) {
      const Philox::ctr_type c = {{block++, index, purpose, 0}};
      const auto r = Philox()(c, key);
      buf = {r[0], r[1], r[2], r[3]};
      left = 4;
    }
    return r123::u01<double>(buf[static_cast<std::size_t>(4 - left--)]);
  }
};

}  // namespace roughgas::engine
