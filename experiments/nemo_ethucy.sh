#!/usr/bin/env bash
# NeMo ETH/UCY variant on the ETH/UCY person split (docs/formats.md): per scene the whole recording
# (all_data/<scene>.txt), pedestrians with id % 10 != 0 train, id % 10 == 0 test.
#   experiments/nemo_ethucy.sh [scene ...]     (default: the five scenes of configs/ethucy)
# EPOCHS (unset: each config's training.epochs) overrides the number of epochs.
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-results/nemo_ethucy}
EPOCHS=${EPOCHS:-}
ep=()
[[ -z $EPOCHS ]] || ep=(--epochs "$EPOCHS")
DATA=${LHMP_DATA_DIR:-datasets}/eth_ucy/sgan_format/all_data
SCENES=("$@")
[[ ${#SCENES[@]} -gt 0 ]] || SCENES=(biwi_eth biwi_hotel crowds_zara01 crowds_zara02 students003)
mkdir -p "$OUT"
for s in "${SCENES[@]}"; do
  "$LHMP" train --config "configs/ethucy/nemo_$s.yaml" --data "$DATA/$s.txt" --data-format sgan \
    --persons train --out "$OUT/nemo_$s.nemo" "${ep[@]}" --resume
  "$LHMP" eval-nll --map "$OUT/nemo_$s.nemo" --data "$DATA/$s.txt" --data-format sgan \
    --persons test --json "$OUT/nemo_$s.json" --per-sample "$OUT/nemo_$s.csv"
done
