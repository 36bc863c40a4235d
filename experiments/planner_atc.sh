#!/usr/bin/env bash
# Flow-aware planning on the ATC map (issue #6; docs/results/planner.md): every pair of
# configs/atc/plan_pairs.yaml with the authors' full-day CLiFF-map, MoD-aware (each cost) against the
# plain shortest path (w_c = 0), then a markdown summary.
#   experiments/planner_atc.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
OUT=${2:-out/planner_atc}
LHMP="$BUILD/apps/lhmp"
MAP=${LHMP_DATA_DIR:-datasets}/atc/mods/cliff_map_20121024_full_day.csv
mkdir -p "$OUT"
for cost in dtc upstream intensity; do
  cfg="$OUT/plan_$cost.yaml"
  # The shipped config with only the cost (and its default weight) changed.
  sed -e "s/^planner: .*/planner: rrtstar/" -e "s/^cost: .*/cost: $cost/" -e "/^w_c:/d" configs/atc/plan.yaml > "$cfg"
  echo "== $cost" >&2
  "$LHMP" plan --map "$MAP" --map-format cliff-matlab-csv --occupancy configs/atc/map.yaml \
    --config "$cfg" --pairs configs/atc/plan_pairs.yaml --out-dir "$OUT/cliff_$cost" \
    --baseline-w-c 0
done
python3 experiments/planner_summary.py "$OUT"/cliff_dtc "$OUT"/cliff_upstream "$OUT"/cliff_intensity
