#pragma once
// The checkpoint: a State in the project's one binary format (serial/bytes.hpp: magic,
// version, length, payload, CRC-32). It holds the exact state, calendar entries included,
// so a restored simulation continues bit-identically. Everything derived from the model
// (geometry, coefficients, the loop's settings) is recomputed on loading, and the restored
// state is checked structurally, so a corrupt file that happens to pass the CRC still
// cannot make the engine read out of range.
#include <cstddef>
#include <span>
#include <vector>

#include "engine/state.hpp"

namespace roughgas::engine {

// Replaces `out` by the checkpoint of `s`.
void save_checkpoint(const State& s, std::vector<std::byte>& out);
// The state saved in `in`, calendar rebuilt. Throws std::runtime_error ("checkpoint: ...")
// for anything that is not a checkpoint of this format version or is damaged.
State load_checkpoint(std::span<const std::byte> in);
// Dimension 3: its own magic, the same layout with 3D records (engine/checkpoint.cpp).
void save_checkpoint(const State3& s, std::vector<std::byte>& out);
State3 load_checkpoint_3d(std::span<const std::byte> in);
bool is_checkpoint_3d(std::span<const std::byte> in);

}  // namespace roughgas::engine
