#pragma once
// A software prefetch that the compiler keeps. GCC 12 deletes __builtin_prefetch (and
// _mm_prefetch) whose address depends on a load through a member, which is every prefetch
// of the engine: objdump of the Release build showed one prefetch instruction left of 14.

namespace roughgas::engine {

inline void prefetch(const void* address) {
  asm volatile("prefetcht0 (%0)" : : "r"(address));
}

}  // namespace roughgas::engine
