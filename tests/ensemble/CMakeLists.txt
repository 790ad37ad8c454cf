# Module ensemble tests: the replica scheduler (thread-count invariance, interrupt, resume).
roughgas_add_tests(roughgas_ensemble_tests ensemble
  LIBS roughgas_ensemble
  SOURCES test_scheduler.cpp test_replica_stop.cpp test_replica.cpp)
