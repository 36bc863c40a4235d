#!/usr/bin/env bash
# NeMo (configs/ethucy/nemo_<scene>.yaml) against the CLiFF-map of configs/ethucy/cliff.yaml on the
# five ETH/UCY scenes, under two splits of each whole scene (all_data/<scene>.txt):
#   person:      ids divisible by 10 test, the others train (docs/formats.md, "The person split")
#   time blocks: 30 s blocks, every 5th block test (--time-blocks 30 --block-modulus 5)
# Per scene and split: train + build on the training side, eval-nll on the test side (not-found
# samples scored at the floor), lhmp compare-nll for the paired one-sided test (d = CLiFF − NeMo).
#   experiments/nemo_vs_cliff_ethucy.sh [scene ...]        (docs/results/nemo.md)
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-results/nemo_vs_cliff_ethucy}
DATA=${LHMP_DATA_DIR:-datasets}/eth_ucy/sgan_format/all_data
SCENES=("$@")
[[ ${#SCENES[@]} -gt 0 ]] || SCENES=(biwi_eth biwi_hotel crowds_zara01 crowds_zara02 students003)
mkdir -p "$OUT"
for s in "${SCENES[@]}"; do
  d=(--data "$DATA/$s.txt" --data-format sgan)
  for split in person blocks; do
    if [[ $split == person ]]; then
      tr=(--persons train) te=(--persons test)
    else
      tr=(--time-blocks 30 --block-modulus 5 --block-side train)
      te=(--time-blocks 30 --block-modulus 5 --block-side test)
    fi
    o="$OUT/${s}_$split"
    "$LHMP" train --quiet --config "configs/ethucy/nemo_$s.yaml" "${d[@]}" "${tr[@]}" \
      --out "$o.nemo" --resume
    "$LHMP" eval-nll --quiet --map "$o.nemo" "${d[@]}" "${te[@]}" --json "$o.nemo.json" \
      --per-sample "$o.nemo.csv"
    "$LHMP" build --quiet --type cliff --config configs/ethucy/cliff.yaml "${d[@]}" "${tr[@]}" \
      --out "$o.cliff.lhmp"
    "$LHMP" eval-nll --quiet --map "$o.cliff.lhmp" "${d[@]}" "${te[@]}" --json "$o.cliff.json" \
      --per-sample "$o.cliff.csv"
    "$LHMP" compare-nll --quiet "$o.nemo.csv" "$o.cliff.csv" --json "$o.compare.json"
  done
done
python3 - "$OUT" "${SCENES[@]}" <<'EOF'
import json, sys
out, scenes = sys.argv[1], sys.argv[2:]
print("| split | scene | test n | NeMo | CLiFF (not found) | d = CLiFF − NeMo [95 % CI] | one-sided p |")
print("|---|---|---|---|---|---|---|")
for split in ("person", "blocks"):
    for s in scenes:
        o = f"{out}/{s}_{split}"
        n, c, k = (json.load(open(f"{o}.{x}.json")) for x in ("nemo", "cliff", "compare"))
        lo, hi = k["ci95_low"], k["ci95_high"]
        print(f"| {split} | {s} | {n['n']} | {n['nll_mean']:.3f} | {c['nll_mean']:.3f} "
              f"({c['not_found']}) | {k['diff_mean']:+.3f} [{lo:+.3f}, {hi:+.3f}] | "
              f"{k['p_value']:.2g} |")
EOF
