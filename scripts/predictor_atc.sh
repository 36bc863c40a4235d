#!/usr/bin/env bash
# Long-term prediction results on the ATC test split (docs/results/predictor.md): ADE/FDE per
# horizon for constant velocity and every available MoD, with the configs/atc/lhmp.yaml protocol
# (constant-velocity continuation where a map has no information), plus the published
# stop-at-the-edge variants and an occupancy-aware run. Maps that are not there are skipped.
#   scripts/predictor_atc.sh
#   LHMP=build/apps/lhmp OUT=out/predictor NEMO=results/nemo_atc/nemo.nemo \
#     CLIFF_HOURLY=out/classical/atc_cliff_hourly.yaml ONLINE=out/classical/atc_online_cliff.yaml \
#     STEF=out/classical/atc_stef.stef scripts/predictor_atc.sh
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-out/predictor}
SEED=${SEED:-42}
NEMO=${NEMO:-results/nemo_atc/nemo.nemo}
CLIFF_HOURLY=${CLIFF_HOURLY:-out/classical/atc_cliff_hourly.yaml}
ONLINE=${ONLINE:-out/classical/atc_online_cliff.yaml}
STEF=${STEF:-out/classical/atc_stef.stef}
D=../shared/data/atc/trajectories_20121024_1hz
MODS=../shared/data/atc/mods
TEST=$(ls $D/*_test.csv.gz)
mkdir -p "$OUT"
# The published stop-at-the-edge behaviour with our nearest-location lookup (works for every map).
STOP_CFG="$OUT/lhmp_stop.yaml"
sed 's/^  no_information: .*/  no_information: stop/' configs/atc/lhmp.yaml > "$STOP_CFG"

predict() {  # name config [args...]
  local name=$1 cfg=$2; shift 2
  echo "== $name"
  "$LHMP" predict --data $TEST --config "$cfg" --seed "$SEED" --quiet \
    --json "$OUT/$name.json" --per-trajectory "$OUT/$name.traj.csv" "$@"
}
have() { [[ -e "$1" ]] || { echo "-- skipping $2: $1 not found"; return 1; }; }

predict cvm configs/atc/lhmp.yaml --predictor cvm
predict cvm_occupancy configs/atc/lhmp.yaml --predictor cvm --occupancy configs/atc/map.yaml
# The authors' full-day CLiFF-map (built from the whole day, test persons included: not held out).
predict cliff_full_day configs/atc/lhmp.yaml --map $MODS/cliff_map_20121024_full_day.csv \
  --png "$OUT/cliff_full_day.png"
predict cliff_full_day_stop "$STOP_CFG" --map $MODS/cliff_map_20121024_full_day.csv
predict cliff_full_day_published configs/atc/lhmp_published.yaml \
  --map $MODS/cliff_map_20121024_full_day.csv
predict cliff_full_day_occupancy configs/atc/lhmp.yaml \
  --map $MODS/cliff_map_20121024_full_day.csv --occupancy configs/atc/map.yaml \
  --png "$OUT/cliff_full_day_occupancy.png"
# The authors' hourly online CLiFF-maps (also built from the whole day's train files).
predict authors_online_hourly configs/atc/lhmp.yaml --map configs/atc/authors_online_cliff_hourly.yaml
predict authors_online_hourly_stop "$STOP_CFG" --map configs/atc/authors_online_cliff_hourly.yaml
# Maps built by this project from the *_train files only.
if have "$NEMO" NeMo; then
  predict nemo configs/atc/lhmp.yaml --map "$NEMO" --png "$OUT/nemo.png"
  predict nemo_occupancy configs/atc/lhmp.yaml --map "$NEMO" --occupancy configs/atc/map.yaml
fi
if have "$CLIFF_HOURLY" "hourly CLiFF"; then
  predict cliff_hourly configs/atc/lhmp.yaml --map "$CLIFF_HOURLY"
  predict cliff_hourly_stop "$STOP_CFG" --map "$CLIFF_HOURLY"
fi
if have "$ONLINE" "online CLiFF"; then
  predict online_cliff configs/atc/lhmp.yaml --map "$ONLINE"
  predict online_cliff_stop "$STOP_CFG" --map "$ONLINE"
fi
if have "$STEF" STeF; then
  predict stef configs/atc/lhmp.yaml --map "$STEF"
  predict stef_stop "$STOP_CFG" --map "$STEF"
fi

# Curves of the main comparison (constant-velocity continuation) and the table.
curves=() labels=()
for n in cvm cvm_occupancy nemo nemo_occupancy cliff_full_day_occupancy cliff_hourly online_cliff stef cliff_full_day authors_online_hourly; do
  [[ -e "$OUT/$n.json" ]] && { curves+=("$OUT/$n.json"); labels+=("$n"); }
done
for m in ade fde; do
  "$LHMP" predict-plot --json "${curves[@]}" --labels "${labels[@]}" --metric $m \
    --title "ATC test split: ${m^^} of the most likely of k = 5 rollouts" --png "$OUT/atc_${m}_curves.png"
done
python3 scripts/predictor_table.py "$OUT"/*.json > "$OUT/table.md"
cat "$OUT/table.md"
# Paired comparisons on the same trajectories (mean difference, 95 % CI, one-sided p).
for pair in "nemo cvm" "nemo cliff_hourly" "nemo_occupancy cvm_occupancy" \
            "nemo_occupancy cliff_full_day_occupancy" "nemo_occupancy cliff_hourly_stop" \
            "cliff_full_day_occupancy cvm_occupancy"; do
  set -- $pair
  [[ -e "$OUT/$1.traj.csv" && -e "$OUT/$2.traj.csv" ]] || continue
  for m in ade fde; do
    echo "#### $1 vs $2 ($m)"
    python3 scripts/predictor_paired.py "$OUT/$1.traj.csv" "$OUT/$2.traj.csv" --metric $m
  done
done > "$OUT/paired.md"
