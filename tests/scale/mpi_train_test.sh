#!/usr/bin/env bash
# Issue 20: `mpirun -np 2 lhmp train --distributed` gives the model of the single-process run with
# the same config and seed (test NLL within 1e-6), resumes exactly from its checkpoint, and reads a
# .lhmpd data cache like the recording. Issue 37: the run's log shows it had two ranks (world_size
# and each rank's share of the rows), so a fallback to one-process jobs fails the test.
# Usage: mpi_train_test.sh LHMP MPIEXEC
set -euo pipefail
lhmp=$1
mpiexec=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
fail() { echo "FAIL: $*"; exit 1; }

# A two-way corridor (eastward above y = 0, westward below), 80 persons × 6 samples, from a fixed
# linear congruential generator (awk, no library random numbers).
gen() {
  awk -v seed="$1" -v n="$2" 'BEGIN {
    s = seed; pi = 3.14159265358979
    for (p = 0; p < n; ++p) {
      s = (s * 1103515245 + 12345) % 2147483648; y = -8 + 16 * s / 2147483648
      s = (s * 1103515245 + 12345) % 2147483648; x = -40 + 60 * s / 2147483648
      s = (s * 1103515245 + 12345) % 2147483648; t = 1351040400 + 40000 * s / 2147483648
      h = y > 0 ? 0.05 : pi - 0.05
      for (k = 0; k < 6; ++k) {
        s = (s * 1103515245 + 12345) % 2147483648; sp = 1 + 0.4 * s / 2147483648
        printf "%.3f,%d,%.3f,%.3f,%.3f,%.3f\n", t + k, 1000 + p, x + k * (y > 0 ? 1 : -1), y, sp, h
      }
    }
  }'
}
gen 17 80 > train.csv
gen 99 30 > test.csv
cat > tiny.yaml <<'YAML'
network: {grid_height: 6, grid_width: 6, grid_features: 4, spatial_hidden: 16, spatial_out: 8,
          siren_hidden: 8, components: 2}
normalization: {bounds: [-60, 80, -40, 20], time_mode: day}
training: {epochs: 2, batch_size: 32, learning_rate: 0.003, seed: 5, threads: 1}
YAML
nll() { "$lhmp" eval-nll --map "$1" --data test.csv --json "$1.json" --quiet > /dev/null
        sed -n 's/.*"nll_mean": *\([-0-9.eE+]*\).*/\1/p' "$1.json"; }
close() { awk -v a="$1" -v b="$2" -v tol="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= tol) }'; }

"$lhmp" train --config tiny.yaml --data train.csv --out single.nemo --quiet > /dev/null
"$mpiexec" -np 2 "$lhmp" train --config tiny.yaml --data train.csv --out dist.nemo --quiet \
  --distributed > /dev/null
# The run really had two ranks (a fallback to one-rank jobs would give the same NLL): its log says
# world_size 2 and two shares of the training rows that sum to all of them; the one-process run
# says world_size 1, and so does --distributed in a process not started by mpirun (with a note).
world() {  # log.json -> "world_size shares..." ; fails if the keys are missing
  python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
s = j["rank_train_samples"]
assert sum(s) == j["train_samples"], (s, j["train_samples"])
print(j["world_size"], *s)' "$1" || fail "$1 has no world_size / rank_train_samples"
}
w=$(world dist.nemo.log.json)
echo "2-rank run: world size and shares: $w"
read -r ws s0 s1 rest <<< "$w"
[ "$ws" = 2 ] || fail "mpiexec -np 2 ran a world of $ws rank(s) ($w): not two ranks"
[ -n "$s1" ] && [ -z "$rest" ] && [ "$s0" -gt 0 ] && [ "$s1" -gt 0 ] ||
  fail "expected two non-empty shares of the training rows, got '$w'"
[ "$(world single.nemo.log.json)" = "1 $((s0 + s1))" ] || fail "the one-process log says $(world single.nemo.log.json)"
"$lhmp" train --config tiny.yaml --data train.csv --out alone.nemo --quiet --distributed \
  > /dev/null 2> alone.err || fail "--distributed outside mpirun failed: $(cat alone.err)"
grep -q "world of 1 rank" alone.err || fail "no note for a one-rank world: $(cat alone.err)"
[ "$(world alone.nemo.log.json | cut -d' ' -f1)" = 1 ] || fail "a one-rank world logs $(world alone.nemo.log.json)"

a=$(nll single.nemo); b=$(nll dist.nemo)
echo "test NLL: single process $a, 2 ranks $b"
close "$a" "$b" 1e-6 || fail "2 ranks give test NLL $b, one process $a (more than 1e-6 apart)"

# Resume: 1 epoch, then --resume to 2 epochs, is the uninterrupted 2-rank run.
"$mpiexec" -np 2 "$lhmp" train --config tiny.yaml --data train.csv --out part.nemo --epochs 1 \
  --quiet --distributed > /dev/null
[ -f part.nemo.ckpt ] || fail "rank 0 wrote no checkpoint"
"$mpiexec" -np 2 "$lhmp" train --config tiny.yaml --data train.csv --out part.nemo --resume \
  --checkpoint part.nemo.ckpt --quiet --distributed > /dev/null
c=$(nll part.nemo)
echo "resumed 2-rank run: $c"
close "$b" "$c" 0 || fail "the resumed 2-rank run gives $c, the uninterrupted one $b"

# The data cache is read like the recording (same model as from the CSV).
"$lhmp" pack train.csv --out train.lhmpd --quiet > /dev/null
"$mpiexec" -np 2 "$lhmp" train --config tiny.yaml --data train.lhmpd --out cache.nemo --quiet \
  --distributed > /dev/null
d=$(nll cache.nemo)
close "$b" "$d" 0 || fail "2 ranks on the .lhmpd cache give $d, on the CSV $b"

# Every rank must run the same command on the same data (a probe, 2026-12-25): another --epochs
# on one rank hung the run, another learning rate or shifted data trained silently, --resume on
# one rank trained on mixed state and hung. Now the odd rank names what differs and the job ends
# (within the timeout; a hang fails the test by it), writing no model.
mismatch() {  # expected-message, then the two ranks' extra arguments, separated by ::
  local want=$1; shift
  local args0=() args1=() side=0
  for x in "$@"; do
    if [ "$x" = :: ]; then side=1; continue; fi
    if [ $side = 0 ]; then args0+=("$x"); else args1+=("$x"); fi
  done
  rm -f odd.nemo
  if timeout 60 "$mpiexec" -np 1 "$lhmp" train --out odd.nemo --quiet --distributed \
       "${args0[@]}" : -np 1 "$lhmp" train --out odd.nemo --quiet --distributed "${args1[@]}" \
       > odd.out 2>&1; then
    fail "ranks with other settings ($*) trained: $(tail -3 odd.out)"
  fi
  grep -q -- "$want" odd.out || fail "no '$want' for ranks given $*: $(tail -5 odd.out)"
  [ ! -f odd.nemo ] || fail "ranks given $* wrote a model"
}
awk -F, 'BEGIN { OFS = "," } { $3 = $3 + 5; print }' train.csv > shifted.csv
T="--config tiny.yaml --data"
mismatch "rank 1's settings or data differ from rank 0's: training.epochs = 2 (rank 0: training.epochs = 3)" \
  $T train.csv --epochs 3 :: $T train.csv
sed 's/learning_rate: 0.003/learning_rate: 0.001/' tiny.yaml > slow.yaml
mismatch "training.learning_rate = 0.001 (rank 0: training.learning_rate = 0.003)" \
  $T train.csv :: --config slow.yaml --data train.csv
mismatch "rank 1's settings or data differ from rank 0's: data: " $T train.csv :: $T shifted.csv
cp part.nemo.ckpt odd.nemo.ckpt
mismatch "resume = true (rank 0: resume = false)" $T train.csv :: $T train.csv --resume
# Without --distributed, mpirun's processes would each train alone and all write --out.
if "$mpiexec" -np 2 "$lhmp" train --config tiny.yaml --data train.csv --out race.nemo --quiet \
     > race.out 2>&1; then
  fail "mpirun -np 2 without --distributed trained"
fi
grep -q "started by mpirun as one of 2 processes without --distributed" race.out ||
  fail "no refusal of mpirun without --distributed: $(tail -3 race.out)"
echo "OK"
