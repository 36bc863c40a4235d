#!/usr/bin/env bash
# Builds the classical maps of dynamics on the ATC train split and scores them on the test split
# (docs/results/classical.md). Usage: experiments/classical_atc.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
LHMP=${1:-build}/apps/lhmp
OUT=${2:-out/classical}
D=${LHMP_DATA_DIR:-datasets}/atc/trajectories_20121024_1hz
mkdir -p "$OUT"
TRAIN=$(ls $D/*_train.csv.gz)
TEST=$(ls $D/*_test.csv.gz)
B="--bounds -60 80 -40 20"

$LHMP build --type cliff --config configs/atc/cliff_hourly.yaml --data $TRAIN --out "$OUT/atc_cliff_hourly.yaml"
$LHMP build --type online-cliff --config configs/atc/online_cliff.yaml --data $TRAIN --out "$OUT/atc_online_cliff.yaml"
$LHMP build --type stef --config configs/atc/stef.yaml --data $TRAIN --out "$OUT/atc_stef.stef"

for m in atc_cliff_hourly.yaml atc_online_cliff.yaml atc_stef.stef; do
  $LHMP eval-nll --map "$OUT/$m" --data $TEST $B --utc-offset-h 9 \
    --json "$OUT/nll_$m.json" --per-sample "$OUT/nll_$m.csv"
  $LHMP eval-nll --map "$OUT/$m" --data $TEST $B --utc-offset-h 9 --exclude-hours 12 \
    --json "$OUT/nll_$m.no12.json"
done
# The original authors' hourly online CLiFF-maps, scored the same way.
$LHMP eval-nll --map configs/atc/authors_online_cliff_hourly.yaml --data $TEST $B --utc-offset-h 9 \
  --json "$OUT/nll_authors_online.json" --per-sample "$OUT/nll_authors_online.csv"
$LHMP eval-nll --map configs/atc/authors_online_cliff_hourly.yaml --data $TEST $B --utc-offset-h 9 \
  --exclude-hours 12 --json "$OUT/nll_authors_online.no12.json"
