roughgas_add_tests(roughgas_structure_tests structure LIBS roughgas_ensemble roughgas_scene roughgas_structure roughgas_engine
  SOURCES test_equilibrium.cpp test_parts.cpp test_replica_hooks.cpp test_diffusion.cpp
          test_registry.cpp test_spheres.cpp)
# The registry's docs table is checked against docs/physics.md.
target_compile_definitions(roughgas_structure_tests PRIVATE ROUGHGAS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
