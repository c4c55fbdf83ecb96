#!/usr/bin/env bash
# Installs the Debian packages sqhoi needs to build and test. Idempotent: does
# nothing (and prints one line) when everything is already installed.
#   scripts/setup.sh            build and test dependencies
#   scripts/setup.sh --peers    only the peer libraries of tools/bench/peers.sh
#                               (oneDNN, OpenCV's Python DNN); never needed to build or test
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libeigen3-dev libgemmlowp-dev nlohmann-json3-dev libcli11-dev
  libopencv-dev
  python3-torch python3-numpy
  crossbuild-essential-arm64 qemu-user qemu-system-arm
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib binutils-arm-none-eabi
  clang libclang-rt-14-dev
)

if [ "${1:-}" = "--peers" ]; then
  # libopenblas0-serial: a real BLAS for PyTorch's fp32 Linears, loaded by peers.sh through
  # LD_LIBRARY_PATH only; the system libblas.so.3 choice is restored below.
  packages=(libdnnl-dev python3-opencv python3-torch python3-numpy g++ libopenblas0-serial)
elif [ $# -gt 0 ]; then
  echo "setup: unknown argument '$1' (use no argument or --peers)" >&2
  exit 2
fi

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
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
# Installing OpenBLAS would switch the system BLAS (auto alternatives): remember and restore it.
blas_alternatives=()
for alt in libblas.so.3-x86_64-linux-gnu liblapack.so.3-x86_64-linux-gnu; do
  value=$(update-alternatives --query "$alt" 2>/dev/null | sed -n 's/^Value: //p' || true)
  [ -n "$value" ] && blas_alternatives+=("$alt=$value")
done
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
for entry in "${blas_alternatives[@]}"; do
  "${sudo_cmd[@]}" update-alternatives --set "${entry%%=*}" "${entry#*=}" >/dev/null
done
echo "setup: done"
