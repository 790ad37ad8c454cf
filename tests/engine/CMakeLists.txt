roughgas_add_tests(roughgas_engine_tests engine LIBS roughgas_engine
  SOURCES test_collision_rule.cpp test_event_calendar.cpp test_simulation.cpp test_physics.cpp
          test_trajectories.cpp test_energy_integrals.cpp test_3d.cpp)
roughgas_add_tests(roughgas_engine_long_tests long LIBS roughgas_engine
  SOURCES test_long.cpp test_long_3d.cpp)

# The engine's prefetches must reach the binary: GCC 12 deleted every __builtin_prefetch of
# the engine without a word (N = 10^6 ran at half speed for it). engine/prefetch.hpp writes
# the instruction out; this counts what was compiled (optimised builds: at -O0 the inline
# function is one out-of-line copy).
find_program(ROUGHGAS_OBJDUMP objdump)
if(ROUGHGAS_OBJDUMP AND CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
  add_test(NAME EnginePrefetchesAreCompiled
           COMMAND sh -c "n=$(${ROUGHGAS_OBJDUMP} -d '$<TARGET_FILE:roughgas_engine>' | grep -c prefetcht0); echo \"$n prefetch instructions\"; test $n -ge 10")
  set_tests_properties(EnginePrefetchesAreCompiled PROPERTIES LABELS engine)
endif()
