#!/usr/bin/env bash
# scripts/reproduce_report.py on a synthetic output folder: every section is written, numbers come
# from the JSON files, missing inputs say "not run", and the paired statistics of
# experiments/common.py (and experiments/predictor_paired.py's table) match hand-computed values.
# Usage: report_test.sh SOURCE_DIR
set -euo pipefail
src=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
R=$work/out
mkdir -p "$R/nemo_atc" "$R/predictor"
echo '{"n": 10, "nll_mean": 1.2345, "nll_std": 0.5, "not_found": 0}' > "$R/nemo_atc/nemo.json"
echo '{"n": 10, "nll_mean": 1.5, "nll_std": 0.6, "not_found": 2}' > "$R/nemo_atc/cliff_full_day.json"
echo '{"n": 10, "diff_mean": 0.2655, "ci95_low": 0.1, "ci95_high": 0.4, "p_value": 0.001}' \
  > "$R/nemo_atc/nemo_vs_cliff_full_day.json"
h() { echo "{\"horizon_s\": $1, \"n\": $2, \"ade_mean\": $3, \"ade_std\": 1, \"fde_mean\": $4, \"fde_std\": 2, \"ade_min_k\": 0, \"fde_min_k\": 0}"; }
echo "{\"evaluated\": 5, \"horizons\": [$(h 10 5 1.5 2.5), $(h 60 3 7.25 12.5)]}" > "$R/predictor/cvm.json"
# Per-trajectory files: A − B = −1, −2, −3 at 60 s (mean −2, sd 1, n 3).
printf 'person_id,trajectory_index,horizon_s,covered,ade,fde,ade_min_k,fde_min_k,most_likely\n' > "$R/predictor/nemo.traj.csv"
cp "$R/predictor/nemo.traj.csv" "$R/predictor/cvm.traj.csv"
for i in 0 1 2; do
  echo "1,$i,60,1,$((i + 1)),0,0,0,0" >> "$R/predictor/nemo.traj.csv"
  echo "1,$i,60,1,$((2 * i + 2)),0,0,0,0" >> "$R/predictor/cvm.traj.csv"
done
printf 'prediction\tabc1234\ta fix\n' > "$R/reruns.tsv"
python3 "$src/scripts/reproduce_report.py" "$R" "$work/REPORT.md" > /dev/null
f=$work/REPORT.md
fail() { echo "FAIL: $*"; exit 1; }
grep -q "Rerun later into the same outputs: prediction at \`abc1234\` (a fix)." "$f" ||
  fail "reruns.tsv not reported in the header"
for s in "## 1." "## 2." "## 3." "## 4." "## 5." "## 6." "## 7."; do grep -q "^$s" "$f" || fail "no section $s"; done
grep -q "| 1.234 ± 0.500 | 0 |" "$f" || fail "NeMo NLL not taken from its JSON"
grep -q "0.266 \[0.100, 0.400\]" "$f" || fail "paired NLL difference not shown"
grep -q "hourly CLiFF-maps (ours) | — | not run" "$f" || fail "missing input not marked 'not run'"
grep -q "| constant velocity | 7.25 ± 1.00 / 12.50 ± 2.00 |" "$f" || fail "60 s prediction row wrong"
grep -q "10 s: 5, 60 s: 3" "$f" || fail "trajectories per horizon wrong"
grep -q "not produced" "$f" || fail "missing picture not reported"
# t critical value for 2 degrees of freedom is 4.303: CI −2 ± 4.303/√3.
python3 - "$src" <<'PY'
import sys
sys.path.insert(0, sys.argv[1])
from experiments import common as pp
a = {("0", "60"): 1.0, ("1", "60"): 2.0, ("2", "60"): 3.0}
b = {("0", "60"): 2.0, ("1", "60"): 4.0, ("2", "60"): 6.0}
n, m, lo, hi, p = pp.compare(a, b)["60"]
assert n == 3 and abs(m + 2) < 1e-12, (n, m)
assert abs(lo - (-2 - 4.302653 / 3 ** 0.5)) < 1e-4 and abs(hi - (-2 + 4.302653 / 3 ** 0.5)) < 1e-4, (lo, hi)
# one-sided p of t = −2 / (1/√3) = −3.4641 with 2 df: 0.03709
assert abs(p - 0.037089) < 1e-4, p
PY
# The same test as the table of experiments/predictor_paired.py.
python3 "$src/experiments/predictor_paired.py" "$R/predictor/nemo.traj.csv" "$R/predictor/cvm.traj.csv" \
  > "$work/paired.md"
grep -q "^| 60 | 3 | -2.000 | \[-4.484, +0.484\] | 0.0371 |$" "$work/paired.md" ||
  fail "predictor_paired.py table wrong: $(cat "$work/paired.md")"
# Written as docs/results.md, the report also splices predictor_goals/goals.md (below its title, "## "
# headings as "#### ") between the markers of docs/results/predictor_goals.md, leaving the rest alone.
mkdir -p "$R/predictor_goals" "$work/docs/results"
printf '# Issue 14 goals\n\nATC: 3 test trajectories\n\n## ATC, free space\n\n| a | b |\n' > "$R/predictor_goals/goals.md"
printf 'hand-written before\n<!-- predictor-goals:begin -->\nold table\n<!-- predictor-goals:end -->\nhand-written after\n' \
  > "$work/docs/results/predictor_goals.md"
python3 "$src/scripts/reproduce_report.py" "$R" "$work/docs/results.md" > /dev/null
want=$(printf 'hand-written before\n<!-- predictor-goals:begin -->\nATC: 3 test trajectories\n\n#### ATC, free space\n\n| a | b |\n<!-- predictor-goals:end -->\nhand-written after')
[ "$(cat "$work/docs/results/predictor_goals.md")" = "$want" ] || fail "goal tables not spliced: $(cat "$work/docs/results/predictor_goals.md")"
printf 'no markers\n' > "$work/docs/results/predictor_goals.md"
if python3 "$src/scripts/reproduce_report.py" "$R" "$work/docs/results.md" > /dev/null 2> "$work/err"; then
  fail "a predictor.md without markers was accepted"
fi
grep -q "predictor_goals.md: no '<!-- predictor-goals:begin -->'" "$work/err" || fail "unclear error: $(cat "$work/err")"
[ "$(cat "$work/docs/results/predictor_goals.md")" = "no markers" ] || fail "predictor_goals.md changed on error"
echo "report_test: all checks passed"
