#!/usr/bin/env bash
# Our Online CLiFF-map of ATC with the authors_python preset and with our defaults, against the
# authors' shipped hourly online maps, scored on the same test samples per local hour
# (docs/results/classical.md, "Presets"). Usage: experiments/classical_authors.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
LHMP=${1:-build}/apps/lhmp
OUT=${2:-out/classical_authors}
DATA=${LHMP_DATA_DIR:-datasets}
D=$DATA/atc/trajectories_20121024_1hz
mkdir -p "$OUT"
TRAIN=$(ls $D/*_train.csv.gz)
TEST=$(ls $D/*_test.csv.gz)
B="--bounds -60 80 -40 20"
T=${LHMP_THREADS:-2}

$LHMP build --type online-cliff --config configs/atc/online_cliff_authors.yaml --data $TRAIN \
  --threads $T --out "$OUT/atc_online_cliff_authors.yaml"
$LHMP build --type online-cliff --config configs/atc/online_cliff.yaml --data $TRAIN \
  --threads $T --out "$OUT/atc_online_cliff.yaml"
for m in atc_online_cliff_authors atc_online_cliff; do
  $LHMP eval-nll --map "$OUT/$m.yaml" --data $TEST $B --utc-offset-h 9 \
    --json "$OUT/nll_$m.json" --per-sample "$OUT/nll_$m.csv"
done
$LHMP eval-nll --map configs/atc/authors_online_cliff_hourly.yaml --data $TEST $B --utc-offset-h 9 \
  --json "$OUT/nll_authors_shipped.json" --per-sample "$OUT/nll_authors_shipped.csv"
python3 experiments/classical_authors_table.py "$OUT/nll_atc_online_cliff.csv" \
  "$OUT/nll_atc_online_cliff_authors.csv" "$OUT/nll_authors_shipped.csv" \
  --ours-manifest "$OUT/atc_online_cliff_authors.yaml" \
  --shipped-dir "$DATA/atc/mods/online_cliff_20121024_hourly" | tee "$OUT/table.md"
