#!/usr/bin/env bash
# Installs g0lab's build and plotting dependencies from Debian packages (when missing) and
# builds into build/ the targets named as arguments (none: every target). Used by both
# quick-start commands: the study builds only `g0lab`, the tests everything;
# G0LAB_EXTRA_PACKAGES names more packages (the tests' Slurm).
set -euo pipefail
cd "$(dirname "$0")/.."
packages=(build-essential cmake libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
          libfmt-dev zlib1g-dev libgtest-dev libbenchmark-dev libomp-dev libsuitesparse-dev libopenblas0-pthread
          python3-matplotlib ${G0LAB_EXTRA_PACKAGES:-})
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  sudo=""; [[ $(id -u) == 0 ]] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi
# G0LAB_WERROR=ON (the tests' build) makes a warning in g0lab's own code an error; unset, the
# build keeps what it had, so the two quick-start commands share one build without a rebuild.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${G0LAB_WERROR:+-DG0LAB_WERROR=$G0LAB_WERROR} >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j "$(nproc)" "${targets[@]}"
