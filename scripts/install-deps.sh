#!/usr/bin/env bash
# Installs exactly the Debian 12 packages voxmatch needs to build, test and benchmark.
# Idempotent: when every package is already installed it does nothing (and never runs
# `apt-get update`); otherwise it refreshes the package lists once and installs the missing
# ones. Run as root (or with sudo available).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev           # rigid transforms, linear algebra
  libopencv-dev           # camera (un)distortion, image decoding and resampling
  libpng-dev              # writing PNG (crops, frames)
  liboctomap-dev          # 3D miner: the occupancy map
  libpcl-dev libopenmpi-dev  # PLY output; PCL's VTK needs MPI's C target
  libceres-dev            # extrinsic refinement
  libplplot-dev plplot-driver-cairo  # charts (PNG through PLplot's cairo driver)
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libspdlog-dev libtbb-dev libboost-dev
  libtorch-dev            # self-supervised learning on crops (module ssl; PyTorch 1.13, CPU)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
