# Replicas across threads, streaming statistics, checkpoints.
roughgas_module(ensemble roughgas_engine Boost::boost Threads::Threads)
