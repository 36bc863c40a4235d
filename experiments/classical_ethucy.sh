#!/usr/bin/env bash
# CLiFF-map, Online CLiFF-map and STeF-map on five ETH/UCY scenes with the person split of
# docs/formats.md (train: id % 10 != 0, test: id % 10 == 0), scored by NLL (docs/results/classical.md).
# Usage: experiments/classical_ethucy.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
LHMP=${1:-build}/apps/lhmp
OUT=${2:-out/classical_ethucy}
D=${LHMP_DATA_DIR:-datasets}/eth_ucy/sgan_format/all_data
mkdir -p "$OUT"
for s in biwi_eth biwi_hotel crowds_zara01 crowds_zara02 students003; do
  $LHMP build --type cliff --config configs/ethucy/cliff.yaml --data-format sgan --persons train \
    --data $D/$s.txt --out "$OUT/${s}_cliff.lhmp"
  $LHMP build --type online-cliff --config configs/ethucy/online_cliff.yaml --data-format sgan \
    --persons train --data $D/$s.txt --out "$OUT/${s}_online.yaml"
  $LHMP build --type stef --config configs/ethucy/stef.yaml --data-format sgan --persons train \
    --data $D/$s.txt --out "$OUT/${s}_stef.stef"
  for m in ${s}_cliff.lhmp ${s}_online.yaml ${s}_stef.stef; do
    $LHMP eval-nll --map "$OUT/$m" --data-format sgan --persons test --data $D/$s.txt \
      --json "$OUT/nll_$m.json" --per-sample "$OUT/nll_$m.csv"
  done
done
