# libFuzzer target for the result-folder readers (summary.json, replicas.bin):
# include(fuzz.cmake) from reports/CMakeLists.txt. Needs clang (libFuzzer), like
# scene/fuzz.cmake; the CTest test "fuzz_result_readers" (label fuzz, 60 s) is defined in
# tests/reports/CMakeLists.txt. Standalone:
#   CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DROUGHGAS_FUZZ=ON -DCMAKE_BUILD_TYPE=Release
#   ninja -C build-fuzz roughgas_fuzz_results
#   build-fuzz/reports/roughgas_fuzz_results -max_len=65536 -max_total_time=300 CORPUS \
#       tests/reports/data/fuzz
if(ROUGHGAS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROUGHGAS_FUZZ=ON needs clang++ (libFuzzer): configure with CXX=clang++")
  endif()
  add_executable(roughgas_fuzz_results ${CMAKE_CURRENT_LIST_DIR}/fuzz_results.cpp)
  target_include_directories(roughgas_fuzz_results PRIVATE ${CMAKE_CURRENT_LIST_DIR}/..)
  target_compile_definitions(roughgas_fuzz_results PRIVATE ROUGHGAS_FUZZ_TARGET=1)
  target_link_libraries(roughgas_fuzz_results PRIVATE roughgas_reports roughgas_ensemble
                                                      nlohmann_json::nlohmann_json)
  # The readers themselves are instrumented (coverage and sanitizers), not only this file:
  # this build folder exists for fuzzing only.
  foreach(_lib roughgas_reports roughgas_ensemble roughgas_serial)
    target_compile_options(${_lib} PRIVATE -g -fsanitize=fuzzer-no-link,address,undefined)
  endforeach()
  target_compile_options(roughgas_fuzz_results PRIVATE -g -fno-omit-frame-pointer
                         -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(roughgas_fuzz_results PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
