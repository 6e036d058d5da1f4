#!/usr/bin/env bash
# Configures and builds loopsim (Release) into build/. Sourced by scripts/run
# (LOOPSIM_TARGETS=loopsim and LOOPSIM_CONFIG without tests and window: only
# what it runs) and scripts/test (everything).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  ${LOOPSIM_CONFIG:--DLOOPSIM_BUILD_TESTS=ON -DLOOPSIM_BUILD_VIEW=ON} >/dev/null
targets=()
for t in ${LOOPSIM_TARGETS:-}; do targets+=(--target "$t"); done
echo "building ${LOOPSIM_TARGETS:-everything} in $root/build ($(nproc) jobs)"
cmake --build "$root/build" -j "$(nproc)" "${targets[@]}"
