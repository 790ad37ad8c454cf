#pragma once
// The initial state: disks placed without overlap (uniformly at random at low density, else
// on a near-hexagonal lattice that melts in the first collisions per disk, else at random
// with a larger budget), Maxwellian velocities with zero momentum and Gaussian spins, both
// rescaled to T_tr0 and T_rot0 exactly. The calendar stays empty: the event loop predicts.
#include <atomic>
#include <cstdint>
#include <vector>

#include "engine/model.hpp"
#include "engine/state.hpp"

namespace roughgas::engine {

// Throws std::invalid_argument ("engine: ...") for a model outside its physical range.
void validate(const Model& m);
// The dimension-3 part of validate (engine/initial_state3.cpp): volume fraction and cube side.
void validate_3d(const Model& m);

// The start of replica (seed, stream) of a valid model, particles listed in their cells.
// Throws std::invalid_argument when the disks cannot be placed at this area fraction, and
// Stopped (engine/simulation.hpp) when *stop becomes true during the placement.
State initial_state(const Model& m, std::uint64_t seed, std::uint64_t stream,
                    const std::atomic<bool>* stop = nullptr);

// A given start (initial.configuration, read and checked by scene/configuration.hpp): N
// positions in [0, L) without overlap; velocities and spins when the file has them (empty:
// drawn from the replica's stream as in initial_state, rescaled to T_tr0 and T_rot0).
struct Configuration {
  std::vector<double> x, y;
  std::vector<double> vx, vy;  // both empty or both N
  std::vector<double> omega;   // empty or N
};
// Throws std::invalid_argument when the configuration does not fit the model (N, box).
State initial_state_from(const Model& m, const Configuration& c, std::uint64_t seed,
                         std::uint64_t stream);

// The same for spheres (dimension 3, engine/initial_state3.cpp): random placement at low phi,
// else the densest-spaced of simple cubic, bcc and fcc lattices that holds N sites (every
// phi <= kFreezing3 at every N), Maxwellian velocities and Gaussian 3-vector spins rescaled
// to T_tr0 = M<v^2>/3 and T_rot0 = I<omega^2>/3 exactly.
State3 initial_state_3d(const Model& m, std::uint64_t seed, std::uint64_t stream,
                        const std::atomic<bool>* stop = nullptr);

}  // namespace roughgas::engine
