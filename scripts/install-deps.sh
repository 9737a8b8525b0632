#!/usr/bin/env bash
# Installs the Debian 12 packages supercav builds and tests with, when missing.
set -euo pipefail
packages=(
  build-essential cmake ninja-build
  libeigen3-dev libxsimd-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev libhdf5-dev
  clang libclang-rt-14-dev
  pybind11-dev python3-dev python3-numpy python3-pandas python3-matplotlib
  python3-dask python3-distributed python3-pytest python3-tqdm python3-h5py python3-scipy
  python3-cvxopt octave
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
