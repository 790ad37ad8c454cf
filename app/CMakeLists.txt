# The roughgas command: CLI, subcommands, runner, progress.
roughgas_module(app roughgas_reports tomlplusplus::tomlplusplus CLI11::CLI11)
# `paper` starts from the shipped scenes/paper-*.toml (ROUGHGAS_SCENES overrides at run time).
target_compile_definitions(roughgas_app PRIVATE ROUGHGAS_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes")
# Replicas over MPI ranks: compiled only in the -DROUGHGAS_MPI=ON build (outside ensemble/'s glob).
if(ROUGHGAS_MPI)
  target_sources(roughgas_app PRIVATE ${CMAKE_SOURCE_DIR}/ensemble/mpi/mpi_ensemble.cpp)
  target_link_libraries(roughgas_app PUBLIC MPI::MPI_CXX)
  target_compile_definitions(roughgas_app PUBLIC ROUGHGAS_MPI=1)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(roughgas main.cpp)
  target_link_libraries(roughgas PRIVATE roughgas_app)
  # The contract: the executable is build/roughgas.
  set_target_properties(roughgas PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()
