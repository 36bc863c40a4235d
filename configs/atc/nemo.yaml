# The published NeMo main model on ATC (docs/nemo.md): 64×64×32 grid, SIREN time branch with FiLM,
# J = 3, time of day (UTC seconds, as the official code), bounds x [−60, 80], y [−40, 20] m.
# Validation by person; decoupled weight decay 0.01 (issue 13: chosen on the validation persons,
# 1.042 → 1.029 against 0 and 0.1; docs/results/nemo.md) and parameter averaging ema_decay 0.999
# (validation and the model use a moving average of the parameters with a memory of about 1000
# Adam steps, half an epoch; chosen on the validation persons: 1.029 → 1.010 against 0 and 0.9999,
# docs/results/nemo.md). configs/atc/nemo_rowsplit.yaml is the published model exactly (row split,
# no weight decay, no averaging).
# Train: lhmp train --config configs/atc/nemo.yaml
#          --data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/*_train.csv.gz --out nemo_atc.nemo
network:
  grid_height: 64
  grid_width: 64
  grid_features: 32
  spatial_hidden: 128
  spatial_out: 64
  time_encoding: siren
  siren_hidden: 128
  siren_omega_first: 30
  siren_omega_hidden: 1
  components: 3
  dropout: 0.0
  layer_norm: false
normalization:
  bounds: [-60, 80, -40, 20]
  time_mode: day
  utc_offset_s: 0
training:
  epochs: 100
  batch_size: 256
  learning_rate: 0.001
  beta1: 0.9
  beta2: 0.999
  epsilon: 1.0e-8
  validation_fraction: 0.1
  split: person
  seed: 42
  threads: 0
  weight_decay: 0.01
  ema_decay: 0.999
