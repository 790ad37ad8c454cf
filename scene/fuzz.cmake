# libFuzzer target for the scene parser: include(fuzz.cmake) from scene/CMakeLists.txt.
# Needs clang (libFuzzer); the CTest test "fuzz_scene_parser" (label fuzz) is defined in
# tests/scene/CMakeLists.txt. Standalone:
#   CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DROUGHGAS_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   ninja -C build-fuzz roughgas_fuzz_scene
#   mkdir -p build-fuzz/corpus && build-fuzz/scene/roughgas_fuzz_scene -dict=scene/fuzz_scene.dict \
#       -max_len=4096 -max_total_time=300 build-fuzz/corpus scenes
if(ROUGHGAS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ROUGHGAS_FUZZ=ON needs clang++ (libFuzzer): configure with CXX=clang++")
  endif()
  # The scene sources themselves (not libroughgas_scene), so they are instrumented too.
  file(GLOB _scene_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
  list(FILTER _scene_sources EXCLUDE REGEX ".*/fuzz_[^/]*\\.cpp$")
  # The lattice limits validation asks (engine/lattice.cpp: pure geometry, no other engine code).
  add_executable(roughgas_fuzz_scene ${CMAKE_CURRENT_LIST_DIR}/fuzz_scene.cpp ${_scene_sources}
                                     ${CMAKE_CURRENT_LIST_DIR}/../engine/lattice.cpp)
  target_include_directories(roughgas_fuzz_scene PRIVATE ${CMAKE_CURRENT_LIST_DIR}/..)
  # toml++ is compiled in (header-only mode) instead of the system .so, so the sanitizers
  # and the coverage instrumentation see the TOML parser too.
  get_target_property(_toml_include tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(roughgas_fuzz_scene SYSTEM PRIVATE ${_toml_include})
  target_compile_definitions(roughgas_fuzz_scene PRIVATE ROUGHGAS_FUZZ_TARGET=1
                             TOML_HEADER_ONLY=1)
  target_link_libraries(roughgas_fuzz_scene PRIVATE nlohmann_json::nlohmann_json)
  target_compile_options(roughgas_fuzz_scene PRIVATE -g -fno-omit-frame-pointer
                         -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(roughgas_fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
