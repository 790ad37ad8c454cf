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
echo "package: installed, found by CMake and pkg-config, consumer ran"
