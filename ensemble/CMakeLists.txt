# Replicas across threads, streaming statistics, checkpoints.
roughgas_module(ensemble roughgas_scene roughgas_structure roughgas_stats roughgas_serial Boost::boost Threads::Threads)
