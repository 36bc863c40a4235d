#!/usr/bin/env bash
# Flow-aware planning on the ATC map with our own maps (issue #6; docs/results/planner.md):
# NeMo (experiments/nemo_atc.sh), hourly CLiFF (lhmp build --config configs/atc/cliff_hourly.yaml) with
# DTC, STeF (lhmp build --config configs/atc/stef.yaml) with upstream on its heading bins; each
# against the plain shortest path (w_c = 0).
#   experiments/planner_atc_ours.sh BUILD_DIR MAPS_DIR [OUT_DIR]
#   MAPS_DIR holds nemo_atc.nemo, atc_cliff_hourly.yaml (+ its .lhmp files) and atc_stef.stef.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:?build dir}
MAPS=${2:?maps dir}
OUT=${3:-out/planner_atc}
LHMP="$BUILD/apps/lhmp"
mkdir -p "$OUT"
run() {  # name map format cost
  local cfg="$OUT/plan_$4.yaml"
  sed -e "s/^planner: .*/planner: rrtstar/" -e "s/^cost: .*/cost: $4/" -e "/^w_c:/d" configs/atc/plan.yaml > "$cfg"
  echo "== $1 ($4)" >&2
  "$LHMP" plan --map "$2" ${3:+--map-format "$3"} --occupancy configs/atc/map.yaml --config "$cfg" \
    --pairs configs/atc/plan_pairs.yaml --out-dir "$OUT/$1_$4" --baseline-w-c 0
}
run nemo "$MAPS/nemo_atc.nemo" "" dtc
run cliff_hourly "$MAPS/atc_cliff_hourly.yaml" "" dtc
run stef "$MAPS/atc_stef.stef" "" upstream
python3 experiments/planner_summary.py "$OUT"/nemo_dtc "$OUT"/cliff_hourly_dtc "$OUT"/stef_upstream
