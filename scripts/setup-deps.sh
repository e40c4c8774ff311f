#!/usr/bin/env bash
# Installs the Debian 12 packages RRF Workbench builds with, if any is missing. Safe to run again.
# clang + libclang-rt-14-dev: the libFuzzer targets (fuzz preset). can-utils, qemu-system-x86,
# busybox-static, cpio, file: the real-SocketCAN stage (scripts/vcan-qemu) and the can-utils round trips.
# libcli11-dev: rrf-trial's command-line parser (header-only). libceres-dev: the solver of rig identification.
# libmatio-dev: the MAT files of `rrf-trial export --mat`.
# postgresql (Debian 12: 15) + libpq-dev: the lab store tests' throwaway server (scripts/pg-test-cluster.sh,
# own directory and port; Debian's default cluster, which installing it creates, is left alone) and libpq.
# octave: the MAT export's test loads the file with Octave's `load`, as an analyst would.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  qtbase5-dev libqwt-qt5-dev libqt5svg5-dev
  libsqlite3-dev libceres-dev libmatio-dev
  postgresql libpq-dev octave
  clang libclang-rt-14-dev
  can-utils qemu-system-x86 busybox-static cpio file
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
