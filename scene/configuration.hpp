#pragma once
// initial.configuration: the extended-XYZ start every replica begins from. The file is
// untrusted input (docs/untrusted-input.md): a regular file opened without blocking, read up
// to a size set by N, every number finite, N disks, the box of system.N and
// system.area_fraction, positions wrapped into the box, no overlapping pair.
#include <memory>
#include <string>

#include "engine/initial_state.hpp"
#include "engine/model.hpp"

namespace roughgas {

// Contacts closer than this (gap below -kConfigurationGapTolerance, in disk radii) are
// refused as overlaps: snapshot.xyz carries 17 digits, so the engine's own contacts pass.
inline constexpr double kConfigurationGapTolerance = 1e-9;

// Reads the first frame of `path`; throws InputError "initial.configuration: PATH: ..." (one
// line) on any problem.
std::shared_ptr<const engine::Configuration> read_configuration(const std::string& path,
                                                                const engine::Model& m);

}  // namespace roughgas
