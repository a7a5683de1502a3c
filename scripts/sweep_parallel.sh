#!/usr/bin/env bash
# The same points as sweep_loop.sh, run by GNU parallel: one `rpl plan` process per point, JOBS at
# a time (default: one per core), then the same merged table. Settings: scripts/sweep_common.sh,
# plus JOBS.
#
#   RPL=target/release/rpl JOBS=2 bash scripts/sweep_parallel.sh
#
# Exit status: 0 when every point succeeded, 1 when a point failed (its row is kept), 2 on bad input
# (parallel stops starting new points after the first bad one).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=scripts/sweep_common.sh
source "$HERE/sweep_common.sh"
JOBS=${JOBS:-0} # 0: parallel's "one per core"

if ! command -v parallel >/dev/null; then
    echo "GNU parallel is not installed (e.g. apt-get install parallel)" >&2
    exit 2
fi
rm -rf "$OUT/points"
# Each job is a fresh bash that sources the common file with the same settings (exported) and runs
# one point; the job's exit status is run_point's (0, or rpl's status ≥ 2 on bad input).
export RPL SCENARIO PLANNER OUT KEY1 KEY2 VALUES1 VALUES2 SETS HERE
seq 0 $((N_POINTS - 1)) |
    parallel --will-cite --halt soon,fail=1 --jobs "$JOBS" \
        'source "$HERE/sweep_common.sh" && run_point {}' || exit 2
merge
