roughgas_add_tests(roughgas_engine_tests engine LIBS roughgas_engine
  SOURCES test_collision_rule.cpp test_event_calendar.cpp test_simulation.cpp test_physics.cpp)
roughgas_add_tests(roughgas_engine_long_tests long LIBS roughgas_engine
  SOURCES test_long.cpp)
