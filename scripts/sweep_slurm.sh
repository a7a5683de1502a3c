#!/usr/bin/env bash
# The same points as sweep_loop.sh on a Slurm cluster: a job array with one task per grid point
# (SLURM_ARRAY_TASK_ID = the point's index in grid order, KEY1 outermost), one `rpl plan` process
# per task, and a merge job that runs after the whole array and writes the same table.
# Settings: scripts/sweep_common.sh (exported to the jobs by sbatch's default --export=ALL), plus
# SBATCH_ARGS (extra sbatch options, e.g. "--partition=short --time=00:10:00").
#
#   RPL=$PWD/target/release/rpl bash scripts/sweep_slurm.sh          # submits array + merge
#   bash scripts/sweep_slurm.sh merge                                # (re)merge by hand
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

if [ "${1:-}" = merge ]; then
    # the merge step: exit 1 when a point failed, 2 when a point has no result
    merge
elif [ -n "${SLURM_ARRAY_TASK_ID:-}" ]; then
    # one array task: one grid point
    if [ "$SLURM_ARRAY_TASK_ID" -ge "$N_POINTS" ]; then
        echo "task $SLURM_ARRAY_TASK_ID is past the grid's $N_POINTS points" >&2
        exit 2
    fi
    run_point "$SLURM_ARRAY_TASK_ID"
else
    # on the login node: submit the array, then the merge once every task has ended (afterany:
    # a failed point still has its row)
    rm -rf "$OUT/points"
    mkdir -p "$OUT"
    export SWEEP_SCRIPTS="$HERE"
    read -r -a extra <<<"${SBATCH_ARGS:-}"
    array=$(sbatch --parsable "${extra[@]}" --array="0-$((N_POINTS - 1))" "$HERE/sweep_slurm.sh")
    merge_job=$(sbatch --parsable "${extra[@]}" --dependency="afterany:${array%%;*}" \
        --job-name=rpl-sweep-merge --output="$OUT/merge-%j.out" "$HERE/sweep_slurm.sh" merge)
    echo "submitted array job $array ($N_POINTS points) and merge job $merge_job; result: $OUT/summary.csv"
fi
