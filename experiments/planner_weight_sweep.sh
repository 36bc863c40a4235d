#!/usr/bin/env bash
# MoD weight sweep on one ATC pair (east_to_west, 17:00 JST) with the authors' full-day CLiFF-map:
# length vs MoD cost vs against-flow share as w_c grows (docs/results/planner.md).
#   experiments/planner_weight_sweep.sh BUILD_DIR [OUT_DIR] [COST]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:?build dir}
OUT=${2:-out/planner_sweep}
COST=${3:-upstream}
LHMP="$BUILD/apps/lhmp"
mkdir -p "$OUT"
sed -e "s/^planner: .*/planner: rrtstar/" -e "s/^cost: .*/cost: $COST/" configs/atc/plan.yaml > "$OUT/plan.yaml"
echo "| w_c | length [m] | MoD cost ($COST) | against-flow share | total cost |"
echo "|---|---|---|---|---|"
for w in 0 0.25 0.5 1 2 4; do
  "$LHMP" plan --map ${LHMP_DATA_DIR:-datasets}/atc/mods/cliff_map_20121024_full_day.csv \
    --map-format cliff-matlab-csv --occupancy configs/atc/map.yaml --config "$OUT/plan.yaml" \
    --start 41 -17 3.1416 --goal -23 1 3.1416 --time 1351065600 --w-c "$w" \
    --json "$OUT/w$w.json" --png "$OUT/w$w.png" 2>/dev/null
  python3 -c "import json;j=json.load(open('$OUT/w$w.json'));print(f\"| $w | {j['length_m']:.1f} | {j['mod_cost']:.1f} | {j['against_flow_fraction']:.3f} | {j['total_cost']:.1f} |\")"
done
