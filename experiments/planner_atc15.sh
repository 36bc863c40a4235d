#!/usr/bin/env bash
# Issue #15's goal measures (docs/results/planner.md): the shipped configs/atc/plan.yaml against the
# shortest path (w_c = 0) on the tuning cases (plan_pairs.yaml + the demo pair) and on the held-out
# cases (plan_pairs_holdout.yaml), with the authors' full-day CLiFF-map and, if given, a NeMo model;
# then the convergence run (20 000 iterations on plan_pairs.yaml).
#   experiments/planner_atc15.sh BUILD_DIR OUT_DIR [NEMO_MODEL]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:?build dir}
OUT=${2:-out/planner15}
NEMO=${3:-}
LHMP="$BUILD/apps/lhmp"
CLIFF=${LHMP_DATA_DIR:-datasets}/atc/mods/cliff_map_20121024_full_day.csv
mkdir -p "$OUT"
# Issue #15 measured RRT* (the shipped planner then; issue #36 made astar_refine the default).
sed 's/^planner: .*/planner: rrtstar/' configs/atc/plan.yaml > "$OUT/plan_rrtstar.yaml"
{ cat configs/atc/plan_pairs.yaml
  echo "  - {name: demo_west_to_east, start: [-23.0, 1.0, 0.0], goal: [41.0, -17.0, 0.0], time: 1351077300}"
} > "$OUT/tuning_pairs.yaml"
plan() {  # MAP FORMAT PAIRS DIR [extra args]
  local map=$1 fmt=$2 pairs=$3 dir=$4; shift 4
  local f=(); [[ -n $fmt ]] && f=(--map-format "$fmt")
  "$LHMP" plan --map "$map" "${f[@]}" --occupancy configs/atc/map.yaml --config "$OUT/plan_rrtstar.yaml" \
    --pairs "$pairs" --out-dir "$OUT/$dir" "$@"
}
plan "$CLIFF" cliff-matlab-csv "$OUT/tuning_pairs.yaml" final_cliff --baseline-w-c 0
plan "$CLIFF" cliff-matlab-csv configs/atc/plan_pairs_holdout.yaml holdout_cliff --baseline-w-c 0
dirs=("$OUT/final_cliff" "$OUT/holdout_cliff")
if [[ -n $NEMO ]]; then
  plan "$NEMO" "" "$OUT/tuning_pairs.yaml" final_nemo --baseline-w-c 0
  plan "$NEMO" "" configs/atc/plan_pairs_holdout.yaml holdout_nemo --baseline-w-c 0
  dirs+=("$OUT/final_nemo" "$OUT/holdout_nemo")
fi
plan "$CLIFF" cliff-matlab-csv configs/atc/plan_pairs.yaml conv --iterations 20000
python3 experiments/planner_goals.py "${dirs[@]}" --convergence "$OUT/conv" --curve-svg "$OUT/convergence.svg"
