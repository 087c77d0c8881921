#!/usr/bin/env bash
# Installs the Debian packages jampack builds, tests and plots with.
# Idempotent: packages already present are skipped; apt-get runs only when something is missing.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libfftw3-dev libgsl-dev libhdf5-dev hdf5-tools
  libboost-test-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev zlib1g-dev
  python3-numpy python3-matplotlib python3-h5py
  pybind11-dev python3-dev python3-pytest  # the Python module (build/python/jampack) and its tests
  python3-ase  # ASE, the reference reader and writer of extended XYZ (tests/test_xyz.cpp)
)
# Optional peers: LAMMPS (oracle for the DEM tests) and MDAnalysis (second H5MD reader).
optional=(lammps python3-mdanalysis)
missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
opt_missing=()
for p in "${optional[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || opt_missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ] || [ ${#opt_missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  if [ ${#missing[@]} -gt 0 ]; then
    $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  for p in "${opt_missing[@]}"; do
    $SUDO apt-get install -y -qq --no-install-recommends "$p" || echo "setup: optional package $p not installed; tests that need it will say so"
  done
fi
