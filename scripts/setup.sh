#!/usr/bin/env bash
# Installs the Debian 12 packages massx needs to build, test and plot, when they are missing.
# Idempotent; run as root (or with sudo available). Prints what it installs.
set -euo pipefail

packages=(
  cmake g++ make
  libeigen3-dev libnlopt-cxx-dev libcli11-dev nlohmann-json3-dev libfmt-dev libboost-dev
  libgtest-dev libbenchmark-dev
  python3 python3-matplotlib python3-numpy python3-scipy
  python3-dev pybind11-dev pybind11-json-dev python3-pytest
  clang libclang-rt-14-dev clang-tidy
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo_cmd=(sudo); else
    echo "setup: not root and no sudo; install these packages: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: installed ${missing[*]}"
