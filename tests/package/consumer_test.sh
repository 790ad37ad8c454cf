#!/usr/bin/env bash
# Installs the build into a fresh prefix, then builds and runs a consumer project against it
# with find_package(roughgas) and with pkg-config; checks the installed files.
set -euo pipefail
build=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
p=$work/prefix
for f in bin/roughgas lib/cmake/roughgas/roughgasConfig.cmake \
         lib/cmake/roughgas/roughgasConfigVersion.cmake lib/pkgconfig/roughgas.pc \
         include/roughgas/engine/simulation.hpp share/roughgas/scenes/demo.toml \
         share/roughgas/docs/contracts.md; do
  [ -e "$p/$f" ] || { echo "not installed: $f"; exit 1; }
done
"$p/bin/roughgas" --version
cmake -S "$source/tests/package/consumer" -B "$work/consumer" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$p" >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer"
PKG_CONFIG_PATH="$p/lib/pkgconfig" c++ -O1 -o "$work/consumer-pc" \
  "$source/tests/package/consumer/main.cpp" $(PKG_CONFIG_PATH="$p/lib/pkgconfig" pkg-config --cflags --libs roughgas)
"$work/consumer-pc"
# The Python module (when built): installed under the prefix, imported from there (not from
# the build tree), and in a directory that interpreter searches for prefix /usr/local.
if [ -n "${ROUGHGAS_PYTHON:-}" ]; then
  site=$p/$ROUGHGAS_PYTHON_INSTALL_DIR
  [ -e "$site/roughgas/__init__.py" ] || { echo "not installed: $ROUGHGAS_PYTHON_INSTALL_DIR/roughgas"; exit 1; }
  (cd "$work" && env -u PYTHONPATH PYTHONPATH="$site" "$ROUGHGAS_PYTHON" - "$site" "$p" <<'PY'
import os, sys
site, prefix = sys.argv[1], sys.argv[2]
import roughgas
assert os.path.realpath(roughgas.__file__).startswith(os.path.realpath(site)), roughgas.__file__
t = roughgas.theory(os.path.join(prefix, "share/roughgas/scenes/demo.toml"))
assert t["steady_state"]["R"] > 0, t
r = roughgas.run(os.path.join(prefix, "share/roughgas/scenes/demo.toml"), replicas=2, threads=1,
                 set={"system.N": 64, "run.equilibrate": 10, "run.sample": 50, "run.samples": 10,
                      "observe.bootstrap": 0})
assert r.summary["replicas"] == 2 and r.observables["T_tr"]["error"] > 0
local = os.path.join("/usr/local", os.path.relpath(site, prefix))
assert local in sys.path, (local, sys.path)
print("python: roughgas", roughgas.__version__, "imported from", site)
PY
  )
fi
echo "package: installed, found by CMake and pkg-config, consumer ran"
