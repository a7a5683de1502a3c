# shellcheck shell=bash
# Shared by sweep_loop.sh, sweep_parallel.sh and sweep_slurm.sh (sourced, not run): the grid's
# settings, and the two ways to run it:
# * sweep_loop.sh: one `rpl plan` process per point (run_point) and a shell merge of their
#   summary.csv files (merge) into a table laid out like `rpl sweep`'s summary.csv (the varied
#   keys, then the summary columns, one row per point (and planner) in grid order, KEY1
#   outermost);
# * sweep_parallel.sh and sweep_slurm.sh: SHARDS `rpl sweep --shard I/SHARDS --resume`
#   processes (run_shard), joined by `rpl sweep --merge` (merge_shards).
#
# Settings (environment variables, with the defaults of the 15-point example sweep):
#   RPL       the rpl binary                          (rpl; e.g. RPL=target/release/rpl)
#   SCENARIO  the scenario file                       (scenarios/paper.toml)
#   PLANNER   nominal, local, optimal or all (all: a row per planner)     (nominal)
#   OUT       the output folder                       (out/<scenario file stem>/sweep_sh)
#   KEY1, VALUES1  the outer axis: a key and its values separated by spaces
#                                                     (plan.horizon, "20 25 30 35 40")
#   KEY2, VALUES2  the inner axis                     (target.tumble_rate, "0.01 0.02 0.03")
#   SETS      extra --set KEY=VALUE overrides for every point, separated by spaces (none)
#   SHARDS    how many shards (shard scripts)         (4)
#   THREADS   threads of each shard's `rpl sweep`     (1)
# Values are passed to rpl as written, so they must not contain spaces.
#
# Layout: sweep_loop.sh writes OUT/points/<i>/summary.csv (and trajectory.csv, scenario.toml)
# for point i = 0 … N-1 and OUT/points/<i>/rc with rpl's exit status; the shard scripts write
# OUT/shard-<I>/summary.csv and summary.csv.journal for I = 1 … SHARDS. Both end with
# OUT/summary.csv (the shard scripts also with OUT/summary.csv.journal, the merged journal).

RPL=${RPL:-rpl}
SCENARIO=${SCENARIO:-scenarios/paper.toml}
PLANNER=${PLANNER:-nominal}
OUT=${OUT:-out/$(basename "${SCENARIO%.*}")/sweep_sh}
KEY1=${KEY1:-plan.horizon}
KEY2=${KEY2:-target.tumble_rate}
VALUES1=${VALUES1:-20 25 30 35 40}
VALUES2=${VALUES2:-0.01 0.02 0.03}
SETS=${SETS:-}
SHARDS=${SHARDS:-4}
THREADS=${THREADS:-1}
# The settings stay plain strings (so they can be exported to parallel's and Slurm's jobs); the
# arrays below are derived from them.
read -r -a V1 <<<"$VALUES1"
read -r -a V2 <<<"$VALUES2"
read -r -a SET_LIST <<<"$SETS"

# the number of grid points
N_POINTS=$((${#V1[@]} * ${#V2[@]}))

# point_values I: sets P1 and P2 to the values of point I (KEY1 outermost, as in `rpl sweep`).
point_values() {
    local i=$1
    P1=${V1[$((i / ${#V2[@]}))]}
    P2=${V2[$((i % ${#V2[@]}))]}
}

# run_point I: plans point I into OUT/points/I with one `rpl plan` process. A point whose plan
# fails (rpl exit 1) still has its summary row, so it is recorded and the sweep goes on; bad input
# (exit 2) or anything else stops with rpl's status.
run_point() {
    local i=$1 dir rc=0
    point_values "$i"
    dir="$OUT/points/$i"
    mkdir -p "$dir"
    local sets=()
    for s in "${SET_LIST[@]}"; do sets+=(--set "$s"); done
    "$RPL" plan "$SCENARIO" --planner "$PLANNER" --quiet "${sets[@]}" \
        --set "$KEY1=$P1" --set "$KEY2=$P2" --out "$dir" || rc=$?
    echo "$rc" >"$dir/rc"
    if [ "$rc" -gt 1 ]; then
        echo "point $i ($KEY1=$P1, $KEY2=$P2): rpl plan exited $rc" >&2
        return "$rc"
    fi
}

# csv_field TEXT: TEXT as one CSV field (quoted when it holds a comma, a quote or a newline).
csv_field() {
    local v=$1
    case $v in
    *[,\"]* | *$'\n'*) printf '"%s"' "${v//\"/\"\"}" ;;
    *) printf '%s' "$v" ;;
    esac
}

# merge: writes OUT/summary.csv from the points' files, atomically (a temporary file renamed into
# place). Returns 1 when a point failed (as `rpl sweep` exits 1), 2 when a point has no result.
merge() {
    local tmp="$OUT/.summary.csv.tmp$$" failed=0 i
    for ((i = 0; i < N_POINTS; i++)); do
        if [ ! -f "$OUT/points/$i/summary.csv" ] || [ ! -f "$OUT/points/$i/rc" ]; then
            echo "point $i has no result in $OUT/points/$i" >&2
            return 2
        fi
    done
    {
        printf '%s,%s,%s\n' "$(csv_field "$KEY1")" "$(csv_field "$KEY2")" "$(head -n 1 "$OUT/points/0/summary.csv")"
        for ((i = 0; i < N_POINTS; i++)); do
            point_values "$i"
            # the plan's data rows (one per planner, in rpl's order), each after the point's values
            tail -n +2 "$OUT/points/$i/summary.csv" | while IFS= read -r row; do
                printf '%s,%s,%s\n' "$(csv_field "$P1")" "$(csv_field "$P2")" "$row"
            done
        done
    } >"$tmp"
    mv "$tmp" "$OUT/summary.csv"
    for ((i = 0; i < N_POINTS; i++)); do
        if [ "$(cat "$OUT/points/$i/rc")" != 0 ]; then
            point_values "$i"
            echo "point $i ($KEY1=$P1, $KEY2=$P2) failed: see $OUT/points/$i" >&2
            failed=$((failed + 1))
        fi
    done
    echo "$N_POINTS points, $failed failed; wrote $OUT/summary.csv"
    [ "$failed" -eq 0 ]
}

# The shard scripts' `rpl sweep` arguments for the same grid: --set for each of SETS, then
# --vary KEY1=V1,V2,… and --vary KEY2=…
SWEEP_ARGS=()
for s in "${SET_LIST[@]}"; do SWEEP_ARGS+=(--set "$s"); done
SWEEP_ARGS+=(--vary "$KEY1=$(IFS=,; echo "${V1[*]}")" --vary "$KEY2=$(IFS=,; echo "${V2[*]}")")

# run_shard I: runs shard I of SHARDS with one `rpl sweep --shard I/SHARDS --resume` process on
# THREADS threads into OUT/shard-I. With --resume, a shard that runs again (a requeued Slurm
# task, the script run again after an interruption) continues its journal. rpl's exit 1 (a
# point failed; its row is kept) is not an error here; bad input (2) or anything else is
# returned.
run_shard() {
    local i=$1 rc=0
    "$RPL" sweep "$SCENARIO" --planner "$PLANNER" "${SWEEP_ARGS[@]}" --jobs "$THREADS" \
        --shard "$i/$SHARDS" --resume --out "$OUT/shard-$i" || rc=$?
    if [ "$rc" -gt 1 ]; then
        echo "shard $i/$SHARDS: rpl sweep exited $rc" >&2
        return "$rc"
    fi
}

# merge_shards: `rpl sweep --merge` of OUT/shard-1 … OUT/shard-SHARDS into OUT (exit 1 when a
# point failed, 2 when a shard is missing, unfinished or of another sweep).
merge_shards() {
    local dirs=() i
    for ((i = 1; i <= SHARDS; i++)); do dirs+=("$OUT/shard-$i"); done
    "$RPL" sweep --merge "${dirs[@]}" --out "$OUT"
}
