#!/usr/bin/env bash
# Installs apx's build and test dependencies from Debian 12 packages (skips what is present).
set -euo pipefail
packages=(build-essential cmake pkg-config python3 libgmp-dev libmpfr-dev libmpfi-dev libboost-dev
          libcgal-dev libeigen3-dev catch2 libcli11-dev nlohmann-json3-dev gnuplot-nox
          python3-mpmath python3-gmpy2 pybind11-dev python3-dev python3-numpy python3-pytest python3-hypothesis
          python3-matplotlib python3-tqdm clang libclang-rt-14-dev
          libopenmpi-dev openmpi-bin
          python3-pip python3-venv python3-setuptools python3-wheel dpkg-dev file man-db)
missing=()
for p in "${packages[@]}"; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y "${missing[@]}"
fi
