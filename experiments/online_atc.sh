#!/usr/bin/env bash
# The ATC online protocol of online NeMo (docs/results/online.md): a model trained on hour 9's train
# file (configs/atc/nemo.yaml), then `lhmp update` with each later hour's train file only (10, 11,
# 13, ..., 20 of 2012-10-24, in order; hour 12 has no train file and gets no update, its test file
# is scored with the model after 11 and reported, not counted in the goals). After every update the
# model is scored on that hour's test file and on every earlier hour's (forgetting). References on
# the same samples: our Online CLiFF-map sequence (configs/atc/online_cliff.yaml) and NeMo trained
# from scratch on hours 9..h (configs/atc/nemo.yaml) at RETRAIN_HOURS.
#   experiments/online_atc.sh                       # into out/online (about 5-10 min on 2 cores)
#   RETRAIN_20=results/nemo_atc/nemo.nemo experiments/online_atc.sh   # reuse a model trained with
#                                               # nemo.yaml on all train files as the hour-20 retrain
#   TUNE=1 OUT=out/online_tune UPDATE_CONFIG=my.yaml experiments/online_atc.sh
#       # the same protocol on the train files only: updates on their train persons, scores on their
#       # held-out persons (--persons test); retrains (on the train persons) only at
#       # TUNE_RETRAIN_HOURS (default none): how the update defaults were chosen
# Resumable: training and updates continue from their checkpoints; a finished step is not redone.
# Writes OUT/summary.json and OUT/online_nll.png.
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-out/online}
UPDATE_CONFIG=${UPDATE_CONFIG:-configs/atc/online_nemo.yaml}
BASE_CONFIG=${BASE_CONFIG:-configs/atc/nemo.yaml}
RETRAIN_HOURS=${RETRAIN_HOURS:-11 15 20}
RETRAIN_20=${RETRAIN_20:-}
THREADS=${THREADS:-2}
D=${LHMP_DATA_DIR:-datasets}/atc/trajectories_20121024_1hz
B=(--bounds -60 80 -40 20)
HOURS=(9 10 11 12 13 14 15 16 17 18 19 20)
if [[ -n "${TUNE:-}" ]]; then
  # ATC ids are mostly multiples of 100: held-out persons are those with id divisible by 7.
  FIT=(--persons train --person-modulus 7); SCORE=(--persons test --person-modulus 7)
  RETRAIN_HOURS=${TUNE_RETRAIN_HOURS:-}  # retrains on the train persons, scored on the held-out ones
  HOURS=(9 10 11 13 14 15 16 17 18 19 20)  # hour 12 has no train file to hold persons out of
  test_file() { echo "$D/atc-1024-$1_train.csv.gz"; }
else
  FIT=(); SCORE=()
  test_file() { echo "$D/atc-1024-$1_test.csv.gz"; }
fi
mkdir -p "$OUT/eval"
score() {  # name map hour
  local j="$OUT/eval/$1_h$3.json"
  [[ -f "$j" && "$j" -nt "$2" ]] && return 0
  "$LHMP" eval-nll --map "$2" --data "$(test_file "$3")" "${SCORE[@]}" "${B[@]}" --threads "$THREADS" \
    --json "$j" --quiet >/dev/null
}

echo "online_atc: base model on hour 9"
[[ -f "$OUT/nemo_9.nemo" ]] || "$LHMP" train --config "$BASE_CONFIG" --data "$D/atc-1024-9_train.csv.gz" \
  "${FIT[@]}" --threads "$THREADS" --out "$OUT/nemo_9.nemo" --resume --quiet
prev="$OUT/nemo_9.nemo"
for h in "${HOURS[@]}"; do
  m="$OUT/nemo_$h.nemo"
  if [[ $h == 12 ]]; then
    m="$OUT/nemo_11.nemo"  # no train file: the model after 11 answers hour 12
  elif [[ $h != 9 && ! -f "$m" ]]; then
    past=(); [[ ! -f "$prev.replay" ]] && past=(--past-data "$D/atc-1024-9_train.csv.gz")
    # Wall and CPU seconds of the whole command (loading and writing included): on a shared machine
    # the wall time grows with the load, the CPU time (user + system) much less; %M: peak memory [KiB].
    timer=(); [[ -x /usr/bin/time ]] && timer=(/usr/bin/time -f '%e %U %S %M' -o "$OUT/nemo_$h.time")
    t0=$(date +%s.%N)
    "${timer[@]}" "$LHMP" update --map "$prev" "${past[@]}" --data "$D/atc-1024-${h}_train.csv.gz" \
      "${FIT[@]}" --config "$UPDATE_CONFIG" --threads "$THREADS" --out "$m" --resume --quiet >/dev/null
    t1=$(date +%s.%N)
    python3 -c "print($t1 - $t0)" > "$OUT/nemo_$h.wall_s"
  fi
  prev=$m
  for e in "${HOURS[@]}"; do  # the model after hour h on hour h and every earlier hour
    (( e > h )) && break
    score "after$h" "$m" "$e"
  done
  printf 'online_atc: after hour %2d: NLL %s on hour %d\n' "$h" \
    "$(python3 -c "import json;print(round(json.load(open('$OUT/eval/after${h}_h$h.json'))['nll_mean'],4))")" "$h"
done

echo "online_atc: Online CLiFF-map sequence"
OC="$OUT/online_cliff/atc_online_cliff.yaml"
[[ -f "$OC" ]] || "$LHMP" build --type online-cliff --config configs/atc/online_cliff.yaml \
  --data "$D"/*_train.csv.gz "${FIT[@]}" --out "$OC" --quiet >/dev/null
for h in "${HOURS[@]}"; do score online_cliff "$OC" "$h"; done

for h in $RETRAIN_HOURS; do
  echo "online_atc: retrain from scratch on hours 9..$h"
  m="$OUT/retrain_$h.nemo"
  if [[ $h == 20 && -n "$RETRAIN_20" ]]; then
    m=$RETRAIN_20
  elif [[ ! -f "$m" ]]; then
    files=(); for e in "${HOURS[@]}"; do (( e > h )) && break; [[ $e != 12 ]] && files+=("$D/atc-1024-${e}_train.csv.gz"); done
    "$LHMP" train --config "$BASE_CONFIG" --data "${files[@]}" "${FIT[@]}" --threads "$THREADS" --out "$m" \
      --resume --quiet
  fi
  score retrain "$m" "$h"
done
python3 experiments/online_summary.py "$OUT" ${RETRAIN_20:+--retrain-20 "$RETRAIN_20"}
"$LHMP" update-plot --summary "$OUT/summary.json" --png "$OUT/online_nll.png" --quiet
