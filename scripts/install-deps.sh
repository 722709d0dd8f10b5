#!/usr/bin/env bash
# Installs the Debian 12 packages mavtrack needs to build and test.
# Skips the apt work entirely when everything is already present, so re-runs are fast.
# Usage: scripts/install-deps.sh [core|dev|bench]   (dev adds clang for the sanitizer build;
# bench adds PCL for the benchmarks' baseline and valgrind for their instruction counts)
set -euo pipefail

profile=${1:-core}
packages=(
  make git ca-certificates g++ cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libtbb-dev
  zlib1g-dev chromium libjs-three  # report test: headless Chromium screenshots (~130 MB); 3D views
  # ROS 1 (docs/ROS.md): bag library, node, and roscore/rosbag for the end-to-end test
  librosbag-storage-dev libroscpp-dev libtopic-tools-dev libstd-msgs-dev libsensor-msgs-dev
  libgeometry-msgs-dev libnav-msgs-dev libvisualization-msgs-dev libdiagnostic-msgs-dev ros-core
)
if [[ "$profile" == dev ]]; then
  packages+=(clang clang-format libclang-rt-14-dev)
fi
if [[ "$profile" == bench ]]; then
  packages+=(libpcl-dev valgrind)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
    missing+=("$p")
  fi
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

echo "Installing: ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "error: not root and sudo is not available" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update
"${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
