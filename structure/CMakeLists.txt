# Structure and dynamics observables of one replica's snapshots: g(r), S(k), number
# fluctuations, contact clusters, velocity correlations, autocorrelations, collision
# statistics, trajectory frames.
roughgas_module(structure roughgas_engine roughgas_serial)
