#!/usr/bin/env bash
# The sweep of sweep_loop.sh on a Slurm cluster in SHARDS shards: a job array with one task per
# shard (SLURM_ARRAY_TASK_ID = I of `rpl sweep --shard I/SHARDS`), each one `rpl sweep` process
# on SLURM_CPUS_PER_TASK threads into OUT/shard-I, and a merge job that runs after the whole
# array (afterany) and joins them with `rpl sweep --merge` into OUT/summary.csv.
# Tasks run with --resume, so a task that is requeued (preempted, or sbatch --requeue) or run
# again continues its journal instead of starting over.
# Settings: scripts/sweep_common.sh (exported to the jobs), plus SBATCH_ARGS (extra sbatch
# options, e.g. "--partition=short --time=00:10:00 --cpus-per-task=4").
#
#   RPL=$PWD/target/release/rpl SHARDS=16 bash scripts/sweep_slurm.sh   # submits array + merge
#   bash scripts/sweep_slurm.sh shard 3                                 # runs shard 3 here
#   bash scripts/sweep_slurm.sh merge                                   # (re)merges by hand
#
# Use absolute paths (or submit from the repository root, where the jobs start by default).
#SBATCH --job-name=rpl-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
# Under sbatch the script runs from a spool copy, so find the common file from SWEEP_SCRIPTS.
HERE=${SWEEP_SCRIPTS:-"$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"}
# shellcheck source=scripts/sweep_common.sh
source "$HERE/sweep_common.sh"

case "${1:-}" in
"" | merge | shard) ;;
*)
    echo "usage: sweep_slurm.sh [merge | shard I] (no argument: submit the array and the merge)" >&2
    exit 2
    ;;
esac
if [ "${1:-}" = merge ]; then
    # the merge step: exit 1 when a point failed, 2 when a shard is missing or unfinished
    merge_shards
elif [ "${1:-}" = shard ]; then
    if [ -z "${2:-}" ]; then
        echo "usage: sweep_slurm.sh shard I (I = 1 … $SHARDS)" >&2
        exit 2
    fi
    run_shard "$2"
elif [ -n "${SLURM_ARRAY_TASK_ID:-}" ]; then
    # one array task: one shard
    if ! [[ $SLURM_ARRAY_TASK_ID =~ ^[0-9]+$ ]] ||
        [ "$SLURM_ARRAY_TASK_ID" -lt 1 ] || [ "$SLURM_ARRAY_TASK_ID" -gt "$SHARDS" ]; then
        echo "SLURM_ARRAY_TASK_ID=$SLURM_ARRAY_TASK_ID is not a shard of 1 … $SHARDS" >&2
        exit 2
    fi
    THREADS=${SLURM_CPUS_PER_TASK:-$THREADS}
    run_shard "$SLURM_ARRAY_TASK_ID"
else
    # on the login node: submit the array, then the merge once every task has ended (afterany:
    # a shard with a failed point still has its rows; a missing shard is the merge's message)
    if ! command -v sbatch >/dev/null; then
        echo "sbatch is not installed: submit from a Slurm login node, or run the shards here with" \
            "sweep_slurm.sh shard I (I = 1 … $SHARDS) and then sweep_slurm.sh merge" >&2
        exit 2
    fi
    mkdir -p "$OUT"
    export RPL SCENARIO PLANNER OUT KEY1 KEY2 VALUES1 VALUES2 SETS SHARDS THREADS
    export SWEEP_SCRIPTS="$HERE"
    read -r -a extra <<<"${SBATCH_ARGS:-}"
    array=$(sbatch --parsable "${extra[@]}" --array="1-$SHARDS" "$HERE/sweep_slurm.sh")
    merge_job=$(sbatch --parsable "${extra[@]}" --dependency="afterany:${array%%;*}" \
        --job-name=rpl-sweep-merge --output="$OUT/merge-%j.out" "$HERE/sweep_slurm.sh" merge)
    echo "submitted array job $array ($SHARDS shards) and merge job $merge_job; result: $OUT/summary.csv"
fi
