#!/usr/bin/env bash
# NeMo (configs/atc/nemo.yaml) against the hourly CLiFF-maps (configs/atc/cliff_hourly.yaml) on ATC
# under a time-block split: the train and test files of 2012-10-24 pooled, 10-minute blocks of the
# recording's clock, every 5th block test (--time-blocks 600 --block-modulus 5), the others train.
# Not-found samples are scored at the floor; lhmp compare-nll gives the paired one-sided test
# (d = CLiFF − NeMo). docs/results/nemo.md, "ATC under the time-block split".
#   OUT=out/atc_blocks experiments/nemo_vs_cliff_atc_blocks.sh     (resumable; 100 epochs ≈ 2 min)
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-results/atc_blocks}
EPOCHS=${EPOCHS:-100}
DATA=${LHMP_DATA_DIR:-datasets}/atc/trajectories_20121024_1hz
mkdir -p "$OUT"
tb=(--time-blocks 600 --block-modulus 5)
"$LHMP" build --quiet --type cliff --config configs/atc/cliff_hourly.yaml --data "$DATA"/*.csv.gz \
  "${tb[@]}" --block-side train --out "$OUT/tb.cliff.yaml"
"$LHMP" train --config configs/atc/nemo.yaml --data "$DATA"/*.csv.gz "${tb[@]}" --block-side train \
  --out "$OUT/tb.nemo" --epochs "$EPOCHS" --resume 2>&1 | grep -v ' epoch ' || true
for m in nemo cliff; do
  map="$OUT/tb.nemo"; [[ $m == cliff ]] && map="$OUT/tb.cliff.yaml"
  "$LHMP" eval-nll --quiet --map "$map" --data "$DATA"/*.csv.gz "${tb[@]}" --block-side test \
    --bounds -60 80 -40 20 --json "$OUT/tb.$m.json" --per-sample "$OUT/tb.$m.csv"
done
"$LHMP" compare-nll --quiet "$OUT/tb.nemo.csv" "$OUT/tb.cliff.csv" --json "$OUT/tb.compare.json"
python3 - "$OUT" <<'PY'
import json, sys
o = sys.argv[1]
n, c, k = (json.load(open(f"{o}/tb.{x}.json")) for x in ("nemo", "cliff", "compare"))
print(f"ATC time blocks: NeMo {n['nll_mean']:.3f}, CLiFF {c['nll_mean']:.3f} ({c['not_found']} not "
      f"found), d = {k['diff_mean']:+.3f} [{k['ci95_low']:+.3f}, {k['ci95_high']:+.3f}], "
      f"p = {k['p_value']:.2g}, n = {n['n']}")
PY
