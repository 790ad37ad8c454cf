#!/bin/sh
# The one-program A/B benchmark: the current engine against the engine of git revision REV.
#
#   bench/engine_ab.sh REV [SCENE N [pairs [collisions/chunk [warm-up/N]]]]
#
# Extracts engine/ and serial/ of REV (git archive) into $AB_DIR/<sha>/old (default
# AB_DIR=build-ab under the repository root; ignored by git, nothing of it is committed),
# renames them (include paths engine/ -> engine_old/, serial/ -> serial_old/; the namespace
# roughgas -> roughgas_old, which covers roughgas::engine and serial's roughgas), compiles
# them with the engine/ and serial/ of the work tree and bench/engine_ab.cpp into one
# program, with the flags of the project's Release build, and runs it. Without SCENE it
# runs the standard comparison: rough driven at N = 11025 and N = 10^6, TC at N = 11025.
# The machine is shared: only ratios from one program count.
set -eu
. "$(dirname "$0")/ab_revision.sh"
dir=$base
CXX=${CXX:-c++}
# As CMAKE_BUILD_TYPE=Release (warnings aside).
FLAGS=${CXXFLAGS:-"-O3 -DNDEBUG -std=c++20 -DBOOST_ALL_NO_LIB"}

rm -rf "$dir/old" "$dir/obj"
mkdir -p "$dir/old" "$dir/obj"
git -C "$root" archive "$sha" engine serial | tar -x -C "$dir/old"
mv "$dir/old/engine" "$dir/old/engine_old"
mv "$dir/old/serial" "$dir/old/serial_old"
for f in "$dir"/old/*/*.hpp "$dir"/old/*/*.cpp; do
  sed -i -e 's|#include "engine/|#include "engine_old/|' \
         -e 's|#include "serial/|#include "serial_old/|' \
         -e 's/\bnamespace roughgas\b/namespace roughgas_old/g' \
         -e 's/\broughgas::/roughgas_old::/g' "$f"
done
if grep -rn 'roughgas::\|namespace roughgas\b' "$dir/old" | grep -v roughgas_old; then
  echo "engine_ab.sh: names of REV left unrenamed (above)" >&2
  exit 1
fi

echo "compiling the engine of $sha and of the work tree ($(git -C "$root" describe --always --dirty))"
objs=""
for src in "$dir"/old/engine_old/*.cpp "$dir"/old/serial_old/*.cpp; do
  o="$dir/obj/old_$(basename "$src" .cpp).o"
  # shellcheck disable=SC2086
  $CXX $FLAGS -I"$dir/old" -c "$src" -o "$o"
  objs="$objs $o"
done
for src in "$root"/engine/*.cpp "$root"/serial/*.cpp; do
  o="$dir/obj/new_$(basename "$src" .cpp).o"
  # shellcheck disable=SC2086
  $CXX $FLAGS -I"$root" -c "$src" -o "$o"
  objs="$objs $o"
done
# shellcheck disable=SC2086
$CXX $FLAGS -I"$root" -I"$dir/old" -c "$root/bench/engine_ab.cpp" -o "$dir/obj/engine_ab.o"
# shellcheck disable=SC2086
$CXX -o "$dir/engine_ab" "$dir/obj/engine_ab.o" $objs -lgsl -lgslcblas -lm

if [ $# -gt 0 ]; then
  exec "$dir/engine_ab" "$@"
fi
"$dir/engine_ab" rough 11025 20
"$dir/engine_ab" tc 11025 20
"$dir/engine_ab" rough 1000000 10
