#!/usr/bin/env bash
# The sweep as a plain sequential shell loop: one `rpl plan --set …` process per grid point, then
# one table like `rpl sweep`'s summary.csv. The reference for `rpl sweep` and for its sharded runs
# (sweep_parallel.sh, sweep_slurm.sh); see scripts/sweep_common.sh for the settings (RPL,
# SCENARIO, PLANNER, OUT, KEY1/VALUES1, KEY2/VALUES2, SETS).
#
#   RPL=target/release/rpl bash scripts/sweep_loop.sh
#
# Exit status: 0 when every point succeeded, 1 when a point failed (its row is kept), 2 on bad input.
set -euo pipefail
# shellcheck source=scripts/sweep_common.sh
source "$(dirname "${BASH_SOURCE[0]}")/sweep_common.sh"

rm -rf "$OUT/points" # no stale point from an earlier, larger grid
for ((i = 0; i < N_POINTS; i++)); do
    run_point "$i"
done
merge
