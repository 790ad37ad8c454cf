#pragma once
// A replica result's bytes without the CPU time it measured (the only field that may differ
// between runs of the same replica): what the ensemble tests compare.
#include <cstddef>
#include <vector>

#include "ensemble/replica.hpp"
#include "serial/bytes.hpp"

namespace roughgas::testing {

inline std::vector<std::byte> bits(ReplicaResult r) {
  r.cpu_s = 0;
  ByteWriter w;
  write_result(w, r);
  return w.bytes();
}

}  // namespace roughgas::testing
