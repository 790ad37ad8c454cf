#!/usr/bin/env bash
# Installs the Debian 12 packages roughgas needs, only those that are missing (idempotent).
set -euo pipefail
packages=(
  build-essential cmake ninja-build git pkg-config
  libeigen3-dev libnlopt-cxx-dev libgsl-dev libboost-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev librandom123-dev
  gnuplot-nox pandoc
  clang libclang-rt-14-dev
  # The Python module (pybind11 + numpy, for Debian's /usr/bin/python3), its tests, the
  # matplotlib example, and headless Chromium for the report screenshot test.
  python3 python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib chromium
)
# Optional: the MPI build (-DROUGHGAS_MPI=ON) and its tests. Open MPI is large, so the default
# set-up leaves it out; ROUGHGAS_WITH_MPI=1 adds it.
mpi_packages=(openmpi-bin libopenmpi-dev)
if [ "${ROUGHGAS_WITH_MPI:-0}" = 1 ]; then
  packages+=("${mpi_packages[@]}")
fi
# One dpkg-query for all (one per package took 8 s on a loaded machine); it fails when a
# package is unknown to dpkg, which is then missing too.
present=" $({ dpkg-query -W -f='${db:Status-Abbrev} ${Package}\n' "${packages[@]}" 2>/dev/null ||
  true; } | awk '$1 == "ii" { printf "%s ", $2 }') "
missing=()
for p in "${packages[@]}"; do
  [[ "$present" == *" $p "* ]] || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
