#!/usr/bin/env bash
# The sweep of sweep_loop.sh in SHARDS shards run by GNU parallel, JOBS at a time (default: one
# per core): each shard is one `rpl sweep --shard I/SHARDS --resume` process into OUT/shard-I,
# then `rpl sweep --merge` joins them into OUT/summary.csv. Settings: scripts/sweep_common.sh
# (SHARDS, THREADS among them), plus JOBS.
#
#   RPL=target/release/rpl SHARDS=4 JOBS=2 bash scripts/sweep_parallel.sh
#
# Run it again after an interruption and the shards continue their journals (delete OUT to
# start over; a changed grid is refused, exit 2, rather than mixed with the old one).
# Exit status: 0 when every point succeeded, 1 when a point failed (its row is kept), 2 on bad
# input (parallel stops starting new shards after the first bad one).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=scripts/sweep_common.sh
source "$HERE/sweep_common.sh"
JOBS=${JOBS:-100%} # 100%: parallel's "one per core" (0 would be "as many as possible")

if ! command -v parallel >/dev/null; then
    echo "GNU parallel is not installed (e.g. apt-get install parallel)" >&2
    exit 2
fi
# Each job is a fresh bash that sources the common file with the same settings (exported) and
# runs one shard; the job's exit status is run_shard's (0, or rpl's status ≥ 2 on bad input).
export RPL SCENARIO PLANNER OUT KEY1 KEY2 VALUES1 VALUES2 SETS SHARDS THREADS HERE
seq 1 "$SHARDS" |
    parallel --will-cite --halt soon,fail=1 --jobs "$JOBS" \
        'source "$HERE/sweep_common.sh" && run_shard {}' || exit 2
merge_shards
