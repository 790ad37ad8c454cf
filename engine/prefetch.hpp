#pragma once
// A software prefetch that the compiler keeps. GCC 12.2 (-O2, -O3) deleted all ten
// __builtin_prefetch calls of the engine, whose addresses it loads through members
// (objdump: one prefetch instruction in the library, the calendar's), so the instruction is
// written out. tests/engine/CMakeLists.txt counts them in the compiled library.

namespace roughgas::engine {

inline void prefetch(const void* address) {
  asm volatile("prefetcht0 (%0)" : : "r"(address));
}

}  // namespace roughgas::engine
