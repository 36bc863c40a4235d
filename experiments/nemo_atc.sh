#!/usr/bin/env bash
# Trains the published NeMo ATC model (configs/atc/nemo.yaml) on all ATC 2012-10-24 train files and
# scores it on all test files next to the original authors' CLiFF-maps (docs/results/nemo.md).
#   experiments/nemo_atc.sh                 # 100 epochs into results/nemo_atc
#   EPOCHS=30 OUT=/tmp/n experiments/nemo_atc.sh
# Resumable: rerun after an interruption and training continues from OUT/nemo_atc.nemo.ckpt.
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-results/nemo_atc}
EPOCHS=${EPOCHS:-100}
CONFIG=${CONFIG:-configs/atc/nemo.yaml}
NAME=${NAME:-nemo}
DATA=${LHMP_DATA_DIR:-datasets}/atc/trajectories_20121024_1hz
MODS=${LHMP_DATA_DIR:-datasets}/atc/mods
mkdir -p "$OUT"
"$LHMP" train --config "$CONFIG" --data "$DATA"/*_train.csv.gz --out "$OUT/$NAME.nemo" \
  --epochs "$EPOCHS" --resume
score() {  # name map [extra args]
  local name=$1 map=$2; shift 2
  "$LHMP" eval-nll --map "$map" --data "$DATA"/*_test.csv.gz --bounds -60 80 -40 20 \
    --utc-offset-h 9 --json "$OUT/$name.json" --per-sample "$OUT/$name.csv" "$@"
  "$LHMP" eval-nll --map "$map" --data "$DATA"/*_test.csv.gz --bounds -60 80 -40 20 \
    --utc-offset-h 9 --exclude-hours 12 --json "$OUT/${name}_no12.json" "$@"
}
score "$NAME" "$OUT/$NAME.nemo"
if [[ "${BASELINES:-1}" == 1 ]]; then
  score cliff_full_day "$MODS/cliff_map_20121024_full_day.csv"
  score online_hourly configs/atc/authors_online_cliff_hourly.yaml
fi
if [[ -f "$OUT/cliff_full_day.csv" && -f "$OUT/online_hourly.csv" ]]; then
  "$LHMP" compare-nll "$OUT/$NAME.csv" "$OUT/cliff_full_day.csv" --json "$OUT/${NAME}_vs_cliff_full_day.json"
  "$LHMP" compare-nll "$OUT/$NAME.csv" "$OUT/online_hourly.csv" --json "$OUT/${NAME}_vs_online_hourly.json"
fi
