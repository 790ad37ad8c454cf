#!/usr/bin/env bash
# Installs the build into a fresh prefix, checks the installed files, then builds and runs
# docs/cpp.md's example project against it (with find_package(roughgas) as the README says,
# and with pkg-config) and compares its output with the page's.
set -euo pipefail
build=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
p=$work/prefix
for f in bin/roughgas lib/cmake/roughgas/roughgasConfig.cmake \
         lib/cmake/roughgas/roughgasConfigVersion.cmake lib/pkgconfig/roughgas.pc \
         include/roughgas/engine/simulation.hpp include/roughgas/engine/model.hpp \
         share/roughgas/scenes/demo.toml share/roughgas/docs/cpp.md share/roughgas/LICENSE share/roughgas/CITATION.cff \
         share/roughgas/docs/contracts.md; do
  [ -e "$p/$f" ] || { echo "not installed: $f"; exit 1; }
done
"$p/bin/roughgas" --version

# docs/cpp.md's project, exactly as written there: its CMakeLists.txt (which must hold the
# README's recipe line for line and leave the C++ standard to the package), its main.cpp, its
# build command and its output.
block() { "$source/tests/package/doc_block.sh" "$@"; }
doc=$source/docs/cpp.md
ex=$work/my_app && mkdir -p "$ex"
block "$doc" cmake >"$ex/CMakeLists.txt"
block "$doc" cpp >"$ex/main.cpp"
block "$doc" "" "Its output" >"$work/expected.txt"
block "$source/README.md" cmake >"$work/readme_recipe.txt"
while IFS= read -r line; do
  grep -qxF -- "$line" "$ex/CMakeLists.txt" ||
    { echo "docs/cpp.md's CMakeLists.txt lacks the README's line: $line"; exit 1; }
done <"$work/readme_recipe.txt"
if grep -q CMAKE_CXX_STANDARD "$ex/CMakeLists.txt"; then
  echo "docs/cpp.md's CMakeLists.txt sets CMAKE_CXX_STANDARD: the package must carry C++20"
  exit 1
fi
(cd "$ex" && cmake -S . -B build -DCMAKE_PREFIX_PATH="$p" >/dev/null && cmake --build build >/dev/null &&
   build/my_app) >"$work/output.txt"
cat "$work/output.txt"
diff -u "$work/expected.txt" "$work/output.txt" ||
  { echo "docs/cpp.md: the example's output differs from the page (above: page -, run +)"; exit 1; }

# The same CMakeLists.txt with another program: the engine alone (consumer/main.cpp).
mkdir -p "$work/consumer"
cp "$ex/CMakeLists.txt" "$work/consumer/"
cp "$source/tests/package/consumer/main.cpp" "$work/consumer/main.cpp"
cmake -S "$work/consumer" -B "$work/consumer/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$p" >/dev/null
cmake --build "$work/consumer/build" >/dev/null
"$work/consumer/build/my_app"

# pkg-config: both programs.
pc() { PKG_CONFIG_PATH="$p/lib/pkgconfig" pkg-config "$@" roughgas; }
c++ -O2 -o "$work/my_app-pc" "$ex/main.cpp" $(pc --cflags --libs)
"$work/my_app-pc" | diff -u "$work/expected.txt" - ||
  { echo "the pkg-config build of docs/cpp.md's example prints something else"; exit 1; }
c++ -O1 -o "$work/consumer-pc" "$source/tests/package/consumer/main.cpp" $(pc --cflags --libs)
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
echo "package: installed, found by CMake and pkg-config, docs/cpp.md's example ran as documented"
