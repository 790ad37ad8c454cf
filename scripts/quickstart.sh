#!/usr/bin/env bash
# The README's two set-up commands:
#   scripts/quickstart.sh run    install what is missing, build (Release) the command only,
#                                run the demo scene, then build the Python module (together
#                                target roughgas_quickstart)
#   scripts/quickstart.sh test   install what is missing, build what the default test suite
#                                runs (target roughgas_tests: not the opt-in `long` tests nor
#                                the benchmarks), run it (Release suite, then engine + hard
#                                cases under ASan/UBSan, then a bounded libFuzzer run of the
#                                scene parser, then the MPI build's tests with 1, 2 and 4 ranks)
# `cmake --build build` builds everything, the long tests and the benchmarks included.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-run}
case "$mode" in run | test) ;; *) echo "usage: scripts/quickstart.sh run|test" >&2; exit 2 ;; esac
jobs=$(nproc)

# The test suite includes the MPI build (about 6 extra minutes); ROUGHGAS_WITH_MPI=0 skips it.
if [ "$mode" = test ]; then export ROUGHGAS_WITH_MPI=${ROUGHGAS_WITH_MPI:-1}; fi
scripts/install-deps.sh
installed=$SECONDS
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null

case "$mode" in
  run)
    # The command first and the demo's result as soon as it exists; then the Python module.
    cmake --build build -j"$jobs" --target roughgas
    built=$SECONDS
    build/roughgas run scenes/demo.toml --out runs/demo
    echo "results: runs/demo/summary.json, runs/demo/report.md, runs/demo/report.html"
    demo=$SECONDS
    cmake --build build -j"$jobs" --target roughgas_quickstart
    echo "quickstart: packages $installed s, configure and build $((built - installed)) s," \
      "demo $((demo - built)) s, Python module $((SECONDS - demo)) s" >&2
    ;;
  test)
    cmake --build build -j"$jobs" --target roughgas_tests
    (cd build && ctest --output-on-failure -j"$jobs" -LE 'long|fuzz')
    # Sanitizer configuration: engine tests and the hard-case suite under ASan + UBSan.
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DROUGHGAS_SANITIZE=ON \
      -DROUGHGAS_BENCH=OFF >/dev/null
    cmake --build build-asan -j"$jobs" --target roughgas roughgas_engine_tests roughgas_hard_tests
    (cd build-asan && ctest --output-on-failure -j"$jobs" -L 'engine|hard')
    # Fuzzing the scene parser for a bounded time (clang's libFuzzer).
    CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Release -DROUGHGAS_FUZZ=ON \
      -DROUGHGAS_TESTS=ON -DROUGHGAS_BENCH=OFF -DROUGHGAS_WERROR=OFF >/dev/null
    cmake --build build-fuzz -j"$jobs" --target roughgas_fuzz_scene roughgas_fuzz_results
    (cd build-fuzz && ctest --output-on-failure -L fuzz)
    # MPI build and its tests (1, 2, 4 ranks on this machine), when Open MPI is installed.
    mpi_h=no
    for d in $(mpicxx --showme:incdirs 2>/dev/null); do [ -f "$d/mpi.h" ] && mpi_h=yes; done
    if command -v mpirun >/dev/null && [ "$mpi_h" = yes ]; then
      cmake -S . -B build-mpi -G Ninja -DCMAKE_BUILD_TYPE=Release -DROUGHGAS_MPI=ON \
        -DROUGHGAS_BENCH=OFF >/dev/null
      cmake --build build-mpi -j"$jobs" --target roughgas roughgas_mpi_tests
      (cd build-mpi && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
        OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_rmaps_base_oversubscribe=1 \
        ctest --output-on-failure -L mpi)
    else
      echo "MPI tests skipped: no Open MPI (ROUGHGAS_WITH_MPI=1 scripts/install-deps.sh)" >&2
    fi
    ;;
esac
