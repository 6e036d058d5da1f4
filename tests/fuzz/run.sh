#!/usr/bin/env bash
# Fuzzes the scene, mechanism, torque-history, flag, viewer-script and
# command-line readers for SECONDS (default 60): tests/fuzz/run.sh [SECONDS]
# [BUILD_DIR]. The corpus grows in BUILD_DIR/corpus (seeded from assets/ and
# tests/fuzz/seeds/); a finding is written to BUILD_DIR/findings/ and makes
# the script fail.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
seconds="${1:-60}"
out="${2:-$root/build/fuzz}"
bin="$("$root/tests/fuzz/build.sh" "$out")"
seeds="$out/seeds"
mkdir -p "$seeds" "$out/corpus" "$out/findings"
# the first byte picks the reader: 0 scene, 1 mechanism, 2 torque history, 3 flags,
# 4 viewer script, 5 command line, 6 graph mechanism
seed() { { printf "\\x$1"; cat "$2"; } > "$seeds/$1-$(basename "$2")"; }
for f in "$root"/assets/scenes/*.json; do seed 00 "$f"; done
for f in "$root"/assets/mechanisms/*.json; do seed 01 "$f"; done
seed 02 "$root/tests/fuzz/seeds/torques.csv"
for f in "$root"/tests/fuzz/seeds/scene-*.json; do seed 00 "$f"; done
for f in "$root"/tests/fuzz/seeds/flags-*.txt; do seed 03 "$f"; done
for f in "$root"/tests/fuzz/seeds/script-*.json; do seed 04 "$f"; done
for f in "$root"/tests/fuzz/seeds/cmd-*.txt; do seed 05 "$f"; done
for f in "$root"/tests/data/graph-*.json "$root"/tests/fuzz/seeds/graph-*.json; do seed 06 "$f"; done
"$bin" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -max_len=32768 -print_final_stats=1 \
  -artifact_prefix="$out/findings/" "$out/corpus" "$seeds"
