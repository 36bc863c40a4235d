#!/usr/bin/env bash
# Long-term prediction results on the ATC test split (docs/results/predictor.md): ADE/FDE per
# horizon for constant velocity and every available MoD, with the configs/atc/lhmp.yaml protocol
# (constant-velocity continuation where a map has no information), plus the published
# stop-at-the-edge variants and an occupancy-aware run. Maps that are not there are skipped.
#   experiments/predictor_atc.sh
#   LHMP=build/apps/lhmp OUT=out/predictor NEMO=results/nemo_atc/nemo.nemo \
#     CLIFF_HOURLY=out/classical/atc_cliff_hourly.yaml ONLINE=out/classical/atc_online_cliff.yaml \
#     STEF=out/classical/atc_stef.stef experiments/predictor_atc.sh
set -euo pipefail
cd "$(dirname "$0")/.."
LHMP=${LHMP:-build/apps/lhmp}
OUT=${OUT:-out/predictor}
SEED=${SEED:-42}
NEMO=${NEMO:-results/nemo_atc/nemo.nemo}
CLIFF_HOURLY=${CLIFF_HOURLY:-out/classical/atc_cliff_hourly.yaml}
ONLINE=${ONLINE:-out/classical/atc_online_cliff.yaml}
STEF=${STEF:-out/classical/atc_stef.stef}
D=${LHMP_DATA_DIR:-datasets}/atc/trajectories_20121024_1hz
MODS=${LHMP_DATA_DIR:-datasets}/atc/mods
TEST=$(ls $D/*_test.csv.gz)
TRAIN=$(ls $D/*_train.csv.gz)
mkdir -p "$OUT"
# The published stop-at-the-edge behaviour with our nearest-location lookup (works for every map).
STOP_CFG="$OUT/lhmp_stop.yaml"
sed 's/^  no_information: .*/  no_information: stop/' configs/atc/lhmp.yaml > "$STOP_CFG"

predict() {  # name config [args...]
  local name=$1 cfg=$2; shift 2
  # The group start velocity of configs/atc/lhmp.yaml (and the stop variant) looks at everyone in
  # the mall: the training split of the same hours as context (the baseline never uses it).
  local context=()
  if [[ ( $cfg == configs/atc/lhmp.yaml || $cfg == "$STOP_CFG" ) && " $* " != *" cvm "* ]]; then
    context=(--context-data $TRAIN)
  fi
  echo "== $name"
  "$LHMP" predict --data $TEST "${context[@]}" --config "$cfg" --seed "$SEED" --quiet \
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

# Scored as the CLiFF-LHMP reference code scores (configs/atc/lhmp_published_code.yaml: stop at
# the map's edge, largest p within r_s, stopped rollouts left out of the horizons they did not
# reach, idle trajectories skipped), and with the truncation alone (*_truncate, idle filter off).
# NeMo as the NeMo authors ran it: sampled at H:30 local time of each hour onto the locations of
# the full-day CLiFF-map (their generate_MoD_files.py), one map per hour ("nemo_hourly").
CODE=configs/atc/lhmp_published_code.yaml
TRUNC="$OUT/lhmp_truncate.yaml"
sed 's/^  idle_window_points: .*/  idle_window_points: 0/' "$CODE" > "$TRUNC"
nearest() { sed 's/^  location_choice: .*/  location_choice: nearest/' "$1" > "$2"; }  # STeF: no p
nearest "$CODE" "$OUT/lhmp_code_nearest.yaml"
nearest "$TRUNC" "$OUT/lhmp_truncate_nearest.yaml"
if have "$NEMO" NeMo; then
  mkdir -p "$OUT/nemo_hourly"
  manifest="$OUT/nemo_hourly/nemo_hourly.yaml"
  printf 'type: sequence\ntime_base: hour_of_day\nutc_offset_h: 9\nmaps:\n' > "$manifest.tmp"
  for h in $(seq 9 20); do
    t=$(( 1351004400 + h * 3600 + 1800 ))  # 2012-10-24 H:30 in Japan (UTC+9)
    "$LHMP" export --map "$NEMO" --locations-from $MODS/cliff_map_20121024_full_day.csv \
      --format lhmp-discrete --time $t --out "$OUT/nemo_hourly/nemo_$h.txt" >/dev/null
    echo "  - {start: $h, end: $((h + 1)), file: nemo_$h.txt, format: lhmp-discrete}" >> "$manifest.tmp"
  done
  mv "$manifest.tmp" "$manifest"
  predict nemo_hourly configs/atc/lhmp.yaml --map "$manifest"
fi
for variant in code truncate; do
  cfg=$CODE; [[ $variant == truncate ]] && cfg=$TRUNC
  predict cvm_$variant "$cfg" --predictor cvm
  predict cliff_full_day_$variant "$cfg" --map $MODS/cliff_map_20121024_full_day.csv
  predict authors_online_hourly_$variant "$cfg" --map configs/atc/authors_online_cliff_hourly.yaml
  [[ -e "$OUT/nemo_hourly/nemo_hourly.yaml" ]] &&
    predict nemo_hourly_$variant "$cfg" --map "$OUT/nemo_hourly/nemo_hourly.yaml"
  have "$CLIFF_HOURLY" "hourly CLiFF" && predict cliff_hourly_$variant "$cfg" --map "$CLIFF_HOURLY"
  have "$ONLINE" "online CLiFF" && predict online_cliff_$variant "$cfg" --map "$ONLINE"
  have "$STEF" STeF && predict stef_$variant "$OUT/lhmp_${variant}_nearest.yaml" --map "$STEF"
done

# Curves of the main comparison (constant-velocity continuation) and the table.
curves=() labels=()
for n in cvm cvm_occupancy nemo nemo_occupancy cliff_full_day_occupancy cliff_hourly online_cliff stef cliff_full_day authors_online_hourly; do
  [[ -e "$OUT/$n.json" ]] && { curves+=("$OUT/$n.json"); labels+=("$n"); }
done
for m in ade fde; do
  "$LHMP" predict-plot --json "${curves[@]}" --labels "${labels[@]}" --metric $m \
    --title "ATC test split: ${m^^} of the most likely of k = 5 rollouts" --png "$OUT/atc_${m}_curves.png"
done
python3 experiments/predictor_table.py "$OUT"/*.json > "$OUT/table.md"
cat "$OUT/table.md"
# Paired comparisons on the same trajectories (mean difference, 95 % CI, one-sided p).
for pair in "nemo cvm" "nemo cliff_hourly" "nemo_occupancy cvm_occupancy" \
            "nemo_occupancy cliff_full_day_occupancy" "nemo_occupancy cliff_hourly_stop" \
            "cliff_full_day_occupancy cvm_occupancy" "nemo_hourly_code cliff_hourly_code" \
            "nemo_hourly_code cliff_full_day_code" "nemo_hourly_code cvm_code" \
            "cliff_hourly_code cvm_code" "nemo_hourly_truncate cliff_hourly_truncate"; do
  set -- $pair
  [[ -e "$OUT/$1.traj.csv" && -e "$OUT/$2.traj.csv" ]] || continue
  for m in ade fde; do
    echo "#### $1 vs $2 ($m)"
    python3 experiments/predictor_paired.py "$OUT/$1.traj.csv" "$OUT/$2.traj.csv" --metric $m
  done
done > "$OUT/paired.md"
