#!/usr/bin/env bash
# Instructions executed per plan (valgrind's callgrind "Ir"), for each planner on the paper scenario:
# a noise-free figure for comparing two versions of the code on a shared machine, where wall times
# wander by 2x. Usage: scripts/instructions.sh [planner ...]   (default: nominal local optimal)
# Needs valgrind; takes about a minute (callgrind runs ~50x slower than native).
set -euo pipefail
cd "$(dirname "$0")/.."
bench=$(cargo bench --bench planners --no-run 2>&1 | grep -o "target/release/deps/planners-[0-9a-f]*" | head -1)
[ -n "$bench" ] || { echo "could not build the planners bench" >&2; exit 1; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for planner in "${@:-nominal local optimal}"; do
  for p in $planner; do
    RPL_BENCH_REPEATS=1 valgrind --tool=callgrind --callgrind-out-file="$out" "$bench" "$p" >/dev/null 2>"$out.log" || true
    ir=$(grep -o "Collected : [0-9]*" "$out.log" | grep -o "[0-9]*$" || echo 0)
    rm -f "$out.log"
    awk -v p="$p" -v ir="$ir" 'BEGIN { printf "%-8s %8.1f M instructions per plan\n", p, ir / 1e6 }'
  done
done
