#!/usr/bin/env bash
# Long-term prediction on ETH/UCY (docs/results/predictor.md): per scene, the held-out pedestrians
# of the person split (all_data/<scene>.txt, id % 10 == 0), observe 3.2 s (8 points), Δt 0.4 s,
# horizons 4.8 s and 12 s, k = 5 (configs/ethucy/lhmp.yaml); constant velocity, NeMo and CLiFF maps
# built from the train pedestrians of the same scene (experiments/nemo_ethucy.sh and lhmp build).
#   NEMO_DIR=results/nemo_ethucy CLIFF_DIR=out/classical/ethucy experiments/predictor_ethucy.sh
# Map files: $NEMO_DIR/nemo_<scene>.nemo and $CLIFF_DIR/<scene>.lhmp (or <scene>_cliff.lhmp);
# missing ones are skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-out/predictor/ethucy}
NEMO_DIR=${NEMO_DIR:-results/nemo_ethucy}
CLIFF_DIR=${CLIFF_DIR:-out/classical/ethucy}
SEED=${SEED:-42}
DATA=${LHMP_DATA_DIR:-datasets}/eth_ucy/sgan_format/all_data
SCENES=("$@")
[[ ${#SCENES[@]} -gt 0 ]] || SCENES=(biwi_eth biwi_hotel crowds_zara01 crowds_zara02 students003)
mkdir -p "$OUT"
for s in "${SCENES[@]}"; do
  common=(--data "$DATA/$s.txt" --data-format sgan --persons test --config configs/ethucy/lhmp.yaml
          --seed "$SEED" --quiet)
  echo "== $s cvm"
  "$LHMP" predict --predictor cvm "${common[@]}" --json "$OUT/${s}_cvm.json"
  if [[ -e "$NEMO_DIR/nemo_$s.nemo" ]]; then
    echo "== $s nemo"
    "$LHMP" predict --map "$NEMO_DIR/nemo_$s.nemo" "${common[@]}" --json "$OUT/${s}_nemo.json"
  else echo "-- no NeMo map for $s"; fi
  cliff="$CLIFF_DIR/$s.lhmp"  # or the name experiments/classical_ethucy.sh writes
  [[ -e "$cliff" ]] || cliff="$CLIFF_DIR/${s}_cliff.lhmp"
  if [[ -e "$cliff" ]]; then
    echo "== $s cliff"
    "$LHMP" predict --map "$cliff" "${common[@]}" --json "$OUT/${s}_cliff.json"
  else echo "-- no CLiFF map for $s"; fi
done
python3 experiments/predictor_table.py "$OUT"/*.json > "$OUT/table.md"
cat "$OUT/table.md"
