#!/usr/bin/env bash
# Installs every Debian 12 package ballastgrid needs (only the missing ones, so a second
# run is fast) and configures and builds the project in Release into ./build.
# Usage: bash scripts/setup.sh            (as root, or with sudo available)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libdeal.ii-dev          # deal.II 9.4 (brings PETSc, MPI, p4est)
  libhdf5-openmpi-dev     # the HDF5 build deal.II links; dem/ uses the same
  libeigen3-dev libgtest-dev
  gnuplot-nox             # PNG plots
  liggghts                # peer code for bench/run_benchmark.sh
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build -j "$jobs" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "setup: built in ./build (log: build.log)"
