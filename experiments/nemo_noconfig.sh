#!/usr/bin/env bash
# `lhmp train` and `lhmp build --type cliff` without a config (every setting from the data or the
# shipped defaults) on recordings held back, scored on held-out people of each: the ETH/UCY scenes
# crowds_zara03, students001 and uni_examples, ids divisible by 10 test (docs/results/nemo.md). The
# no-config rule was chosen by experiments/nemo_noconfig_sweep.py on validation persons carved out of
# the training persons only (of these three and the other five scenes); no test person chose it.
#   experiments/nemo_noconfig.sh [scene ...]
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-results/nemo_noconfig}
DATA=${LHMP_DATA_DIR:-datasets}/eth_ucy/sgan_format/all_data
SCENES=("$@")
[[ ${#SCENES[@]} -gt 0 ]] || SCENES=(crowds_zara03 students001 uni_examples)
mkdir -p "$OUT"
for s in "${SCENES[@]}"; do
  d=(--data "$DATA/$s.txt" --data-format sgan)
  o="$OUT/$s"
  "$LHMP" train "${d[@]}" --persons train --out "$o.nemo" --resume 2>&1 | grep -v ' epoch ' || true
  "$LHMP" eval-nll --quiet --map "$o.nemo" "${d[@]}" --persons test --json "$o.nemo.json" \
    --per-sample "$o.nemo.csv"
  "$LHMP" build --quiet --type cliff "${d[@]}" --persons train --out "$o.cliff.lhmp"
  "$LHMP" eval-nll --quiet --map "$o.cliff.lhmp" "${d[@]}" --persons test --json "$o.cliff.json" \
    --per-sample "$o.cliff.csv"
  "$LHMP" compare-nll --quiet "$o.nemo.csv" "$o.cliff.csv" --json "$o.compare.json"
done
python3 - "$OUT" "${SCENES[@]}" <<'PY'
import json, sys
out, scenes = sys.argv[1], sys.argv[2:]
print("| scene | test n | NeMo, no config | CLiFF, no config (not found) | d = CLiFF − NeMo [95 % CI] | one-sided p |")
print("|---|---|---|---|---|---|")
for s in scenes:
    n, c, k = (json.load(open(f"{out}/{s}.{x}.json")) for x in ("nemo", "cliff", "compare"))
    print(f"| {s} | {n['n']} | {n['nll_mean']:.3f} | {c['nll_mean']:.3f} ({c['not_found']}) | "
          f"{k['diff_mean']:+.3f} [{k['ci95_low']:+.3f}, {k['ci95_high']:+.3f}] | {k['p_value']:.2g} |")
PY
