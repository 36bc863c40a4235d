#!/usr/bin/env bash
# The learned forecasters on the ATC split (docs/forecaster.md, docs/results/predictor.md
# "Learned forecasters"): the MLP peer (seeds), hourly CLiFF-maps of the train split and their two
# person folds, the map-conditioned mixture with cross-fitted features, its zero-map retraining,
# each scored on the product's and the peer's windows. Usage:
#   SEEDS="0 1 2 3 4" MIX_SEEDS="0" experiments/forecaster_atc.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
LHMP=${LHMP:-${1:-build}/apps/lhmp}
OUT=${2:-out/forecaster}
D=${LHMP_DATA_DIR:-datasets}/atc/trajectories_20121024_1hz
mkdir -p "$OUT"
TRAIN=$(ls $D/*_train.csv.gz)
TEST=$(ls $D/*_test.csv.gz)
CFG=configs/atc/forecaster.yaml
PEER=configs/atc/forecaster_peer.yaml
COMMON="--config $CFG --scale-bounds -60 80 -40 20 --threads ${THREADS:-2}"
score() {  # model name [map]
  local extra=${3:+--map $3}
  $LHMP predict --predictor forecaster --forecaster "$OUT/$1" $extra --data $TEST --config $CFG \
    --seed 42 --json "$OUT/$2.json" --per-trajectory "$OUT/$2.traj.csv" --quiet
  $LHMP predict --predictor forecaster --forecaster "$OUT/$1" $extra --data $TEST --config $PEER \
    --seed 42 --json "$OUT/$2_peer.json" --per-trajectory "$OUT/$2_peer.traj.csv" --quiet
}
for s in ${SEEDS:-0}; do
  [ -f "$OUT/mlp_s$s.lhmpf" ] || $LHMP train-forecaster --kind mlp --data $TRAIN $COMMON --seed $s \
    --out "$OUT/mlp_s$s.lhmpf"
  score mlp_s$s.lhmpf mlp_s$s
done
if [ -n "${MIX_SEEDS:-}" ]; then
  # Hourly CLiFF-maps: of all training persons, and without the even / the odd ids (cross-fitting).
  for f in all:all even:train odd:test; do
    name=${f%%:*}
    persons=${f##*:}
    [ -f "$OUT/cliff_$name.yaml" ] || $LHMP build --type cliff --config configs/atc/cliff_hourly.yaml \
      --data $TRAIN --persons $persons --person-modulus 2 --out "$OUT/cliff_$name.yaml" --quiet
  done
  for s in $MIX_SEEDS; do
    [ -f "$OUT/mix_cliff_s$s.lhmpf" ] || $LHMP train-forecaster --data $TRAIN $COMMON --seed $s \
      --map "$OUT/cliff_all.yaml" --fold-maps "$OUT/cliff_even.yaml" "$OUT/cliff_odd.yaml" \
      --out "$OUT/mix_cliff_s$s.lhmpf"
    score mix_cliff_s$s.lhmpf mix_cliff_s$s "$OUT/cliff_all.yaml"
    [ -f "$OUT/mix_zero_s$s.lhmpf" ] || $LHMP train-forecaster --data $TRAIN $COMMON --seed $s \
      --zero-map-inputs --out "$OUT/mix_zero_s$s.lhmpf"
    score mix_zero_s$s.lhmpf mix_zero_s$s
  done
fi
