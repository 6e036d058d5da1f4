#!/usr/bin/env bash
# Builds the libFuzzer target with clang: tests/fuzz/build.sh [BUILD_DIR]
# (default build/fuzz). Prints the binary's path.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
out="${1:-$root/build/fuzz}"
cmake -S "$root/tests/fuzz" -B "$out" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE= >/dev/null
cmake --build "$out" -j "$(nproc)" >&2
echo "$out/fuzz_loaders"
