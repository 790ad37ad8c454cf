#!/usr/bin/env bash
# The README's two set-up commands:
#   scripts/quickstart.sh run    install what is missing, build (Release), run the demo scene
#   scripts/quickstart.sh test   install what is missing, build, run the whole default test suite
#                                (Release suite, then engine + hard cases under ASan/UBSan,
#                                then a bounded libFuzzer run of the scene parser)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-run}
jobs=$(nproc)

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"

case "$mode" in
  run)
    build/roughgas run scenes/demo.toml --out runs/demo
    echo "results: runs/demo/summary.json, runs/demo/report.md, runs/demo/report.html"
    ;;
  test)
    (cd build && ctest --output-on-failure -j"$jobs" -LE 'long|fuzz')
    # Sanitizer configuration: engine tests and the hard-case suite under ASan + UBSan.
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DROUGHGAS_SANITIZE=ON \
      -DROUGHGAS_BENCH=OFF >/dev/null
    cmake --build build-asan -j"$jobs"
    (cd build-asan && ctest --output-on-failure -j"$jobs" -L 'engine|hard')
    # Fuzzing the scene parser for a bounded time (clang's libFuzzer).
    CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Release -DROUGHGAS_FUZZ=ON \
      -DROUGHGAS_TESTS=ON -DROUGHGAS_BENCH=OFF -DROUGHGAS_WERROR=OFF >/dev/null
    cmake --build build-fuzz -j"$jobs" --target roughgas_fuzz_scene
    (cd build-fuzz && ctest --output-on-failure -L fuzz)
    ;;
  *)
    echo "usage: scripts/quickstart.sh run|test" >&2
    exit 2
    ;;
esac
