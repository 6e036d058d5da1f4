#!/usr/bin/env bash
# Installs the Debian packages loopsim needs, only those that are missing.
# Sourced by scripts/run and scripts/test.
set -euo pipefail
# scripts/run needs the first group only (LOOPSIM_DEPS=run); scripts/test all.
LOOPSIM_PACKAGES=(cmake ninja-build g++ pkg-config libeigen3-dev libode-dev libosmesa6-dev libimgui-dev
                  libstb-dev nlohmann-json3-dev zlib1g-dev libdeflate-dev ffmpeg fonts-dejavu-core)
if [ "${LOOPSIM_DEPS:-all}" != run ]; then
  LOOPSIM_PACKAGES+=(libgtest-dev libbenchmark-dev
                     libglfw3-dev xvfb xauth libgl1-mesa-dri  # loopsim view: window, test display, llvmpipe under GLX
                     clang libclang-rt-14-dev)  # clang and its libFuzzer runtime: tests/fuzz/ (a Recommends only)
fi
missing=()
for p in "${LOOPSIM_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
