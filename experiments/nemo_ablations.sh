#!/usr/bin/env bash
# The paper's ablations on ATC (temporal encodings; J ∈ {1..5}; grid 16/32/64), each trained for
# EPOCHS epochs (default 100) and scored on all ATC test files (docs/results/nemo.md).
#   EPOCHS=10 experiments/nemo_ablations.sh [name ...]   (names: nemo nemo_timegrid nemo_fourier ...)
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
EPOCHS=${EPOCHS:-100}
OUT=${OUT:-results/nemo_ablations_e$EPOCHS}
DATA=${LHMP_DATA_DIR:-datasets}/atc/trajectories_20121024_1hz
NAMES=("$@")
[[ ${#NAMES[@]} -gt 0 ]] || NAMES=(nemo nemo_timegrid nemo_fourier nemo_j1 nemo_j2 nemo_j4 nemo_j5 nemo_grid16 nemo_grid32)
mkdir -p "$OUT"
for n in "${NAMES[@]}"; do
  "$LHMP" train --config "configs/atc/$n.yaml" --data "$DATA"/*_train.csv.gz --out "$OUT/$n.nemo" \
    --epochs "$EPOCHS" --resume
  "$LHMP" eval-nll --map "$OUT/$n.nemo" --data "$DATA"/*_test.csv.gz --bounds -60 80 -40 20 \
    --json "$OUT/$n.json"
done
