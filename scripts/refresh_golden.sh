#!/usr/bin/env bash
# Regenerates the golden files of tests/golden/ deliberately (docs/scripting.md):
#   paper/         rpl plan scenarios/paper.toml, all planners: the summaries (3001 samples)
#   paper_301/     the same at plan.samples=301: summaries and trajectories (every 10th row of
#                  the full plan, since the integration step stays 0.01 s), small enough to keep
# Review the change with `rpl compare` (or git diff) before committing it.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
rpl=target/release/rpl
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$rpl" plan scenarios/paper.toml --quiet --out "$tmp/paper"
"$rpl" plan scenarios/paper.toml --quiet --set plan.samples=301 --out "$tmp/paper_301"
for g in paper paper_301; do
    if [ -d "tests/golden/$g" ]; then
        echo "== $g: changes against the current golden files (exit 1 = values differ)"
        "$rpl" compare "tests/golden/$g" "$tmp/$g" --rtol 1e-9 || true
    fi
done
rm -rf tests/golden/paper tests/golden/paper_301
mkdir -p tests/golden
cp -r "$tmp/paper" tests/golden/paper
cp -r "$tmp/paper_301" tests/golden/paper_301
# the full-resolution trajectories are not kept (8 MB); paper_301 holds their every 10th row
rm -f tests/golden/paper/*/trajectory.csv
echo "refreshed tests/golden/paper and tests/golden/paper_301; review and commit them"
