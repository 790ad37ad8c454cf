# The MPI build end to end: the real executable under mpirun with 1, 2 and 4 ranks on this
# machine must give the bits of the single-process run (ctest -L mpi).
roughgas_add_tests(roughgas_mpi_tests mpi
  LIBS nlohmann_json::nlohmann_json
  SOURCES test_mpi_cli.cpp)
target_compile_definitions(roughgas_mpi_tests PRIVATE ROUGHGAS_EXE="$<TARGET_FILE:roughgas>"
                           ROUGHGAS_MPIEXEC="${MPIEXEC_EXECUTABLE}")
target_include_directories(roughgas_mpi_tests PRIVATE ${CMAKE_SOURCE_DIR})
add_dependencies(roughgas_mpi_tests roughgas)
