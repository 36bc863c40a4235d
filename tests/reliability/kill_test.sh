#!/usr/bin/env bash
# Interrupted work (issue #8): kills `lhmp train`, `lhmp build` and `lhmp train-forecaster` with
# SIGKILL at pseudo-random points and checks that (1) no half-written output is ever left under the final name — whatever
# is there loads as a map — and (2) `lhmp train --resume` ends with the same model as an
# uninterrupted run (same weights: every test sample's NLL identical to the last digit; the model
# file's header also records wall-clock timings, which differ), and a rerun of `lhmp build` with
# exactly the bytes of an uninterrupted build.
# Usage: kill_test.sh LHMP_BINARY SOURCE_DIR
set -euo pipefail
lhmp=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
RANDOM=20261212  # the kill points are pseudo-random but reproducible
train=$src/data/atc/atc-1024-20_train.csv.gz
test=$src/data/atc/atc-1024-20_test.csv.gz
targs=(--config "$src/configs/demo/nemo.yaml" --data "$train" --epochs 12 --threads 2 --seed 7)
bargs=(--type cliff --config "$src/configs/atc/cliff_hourly.yaml" --data "$train" --threads 2)

nlls() {  # per-sample NLLs of a model, printed as the shortest round-trip decimal
  "$lhmp" eval-nll --map "$1" --data "$test" --json "$work/n.json" --per-sample "$2" >/dev/null 2>&1
}

loads() {  # the file under the final name must be a complete map
  "$lhmp" eval-nll --map "$1" --data "$test" --json "$work/check.json" >/dev/null 2>&1 || {
    echo "FAIL: $1 exists but does not load"; exit 1; }
}

"$lhmp" train "${targs[@]}" --out "$work/ref.nemo" >/dev/null 2>&1
nlls "$work/ref.nemo" "$work/ref.csv"
"$lhmp" build "${bargs[@]}" --out "$work/ref/cliff.yaml" >/dev/null 2>&1 || {
  mkdir -p "$work/ref"; "$lhmp" build "${bargs[@]}" --out "$work/ref/cliff.yaml" >/dev/null; }

kills=0
for round in 1 2 3 4; do
  rm -f "$work"/k.nemo*
  attempts=0
  while :; do
    attempts=$((attempts + 1))
    resume=(); [ $attempts -gt 1 ] && resume=(--resume)
    "$lhmp" train "${targs[@]}" "${resume[@]}" --out "$work/k.nemo" >/dev/null 2>&1 &
    pid=$!
    delay=$(printf '0.%03d' $((RANDOM % 900 + 50)))
    sleep "$delay"
    if kill -9 "$pid" 2>/dev/null; then
      wait "$pid" 2>/dev/null || true
      kills=$((kills + 1))
      [ -e "$work/k.nemo" ] && loads "$work/k.nemo"
      [ $attempts -lt 6 ] && continue
      "$lhmp" train "${targs[@]}" --resume --out "$work/k.nemo" >/dev/null 2>&1
    else
      wait "$pid"
    fi
    break
  done
  nlls "$work/k.nemo" "$work/k.csv"
  cmp -s "$work/k.csv" "$work/ref.csv" || { echo "FAIL: train round $round (after $attempts starts) differs from the uninterrupted run"; exit 1; }
  echo "train round $round: $attempts start(s), final model identical to the uninterrupted run"
done

for round in 1 2 3; do
  rm -rf "$work/b"; mkdir -p "$work/b"
  "$lhmp" build "${bargs[@]}" --out "$work/b/cliff.yaml" >/dev/null 2>&1 &
  pid=$!
  sleep "$(printf '0.%03d' $((RANDOM % 900 + 50)))"
  if kill -9 "$pid" 2>/dev/null; then kills=$((kills + 1)); fi
  wait "$pid" 2>/dev/null || true
  [ -e "$work/b/cliff.yaml" ] && loads "$work/b/cliff.yaml"
  "$lhmp" build "${bargs[@]}" --out "$work/b/cliff.yaml" >/dev/null 2>&1
  for f in "$work"/ref/*.lhmp "$work/ref/cliff.yaml"; do
    cmp -s "$f" "$work/b/$(basename "$f")" || { echo "FAIL: build round $round: $(basename "$f") differs"; exit 1; }
  done
  echo "build round $round: rebuilt output identical to the uninterrupted build"
done
# lhmp train-forecaster (issue 40): a checkpoint after every epoch, so kills land before, during
# and after its writes; the resumed model file must be byte-identical to an uninterrupted run's
# (the file holds no timings), and whatever stands under the final name must load and predict.
fargs=(--kind mlp --data "$train" --config "$src/configs/atc/lhmp.yaml" --scale-bounds -60 80 -40 20
  --epochs 150 --threads 2 --seed 3 --checkpoint-every 0)
floads() {
  "$lhmp" predict --predictor forecaster --forecaster "$1" --data "$test" \
    --config "$src/configs/atc/forecaster.yaml" --json "$work/f.json" >/dev/null 2>&1 || {
    echo "FAIL: $1 exists but does not load as a forecaster"; exit 1; }
}
"$lhmp" train-forecaster "${fargs[@]}" --out "$work/ref.lhmpf" >/dev/null 2>&1
for round in 1 2 3; do
  rm -f "$work"/k.lhmpf*
  attempts=0
  while :; do
    attempts=$((attempts + 1))
    resume=(); [ $attempts -gt 1 ] && resume=(--resume)
    "$lhmp" train-forecaster "${fargs[@]}" "${resume[@]}" --out "$work/k.lhmpf" >/dev/null 2>&1 &
    pid=$!
    sleep "$(printf '0.%03d' $((RANDOM % 900 + 50)))"
    if kill -9 "$pid" 2>/dev/null; then
      wait "$pid" 2>/dev/null || true
      kills=$((kills + 1))
      [ -e "$work/k.lhmpf" ] && floads "$work/k.lhmpf"
      [ $attempts -lt 6 ] && continue
      "$lhmp" train-forecaster "${fargs[@]}" --resume --out "$work/k.lhmpf" >/dev/null 2>&1
    else
      wait "$pid"
    fi
    break
  done
  cmp -s "$work/k.lhmpf" "$work/ref.lhmpf" || { echo "FAIL: train-forecaster round $round (after $attempts starts) differs from the uninterrupted run"; exit 1; }
  echo "train-forecaster round $round: $attempts start(s), model file identical to the uninterrupted run"
done
echo "kill test: $kills SIGKILLs, no half-written output, resumed results identical"
