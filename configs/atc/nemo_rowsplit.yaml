# The published NeMo main model with the published train/validation split: a random 10 % of the
# training *rows* (every person on both sides), as the official code does. configs/atc/nemo.yaml
# splits by person, which validation cannot fool; this file reproduces the published protocol.
# Train: lhmp train --config configs/atc/nemo_rowsplit.yaml
#          --data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/*_train.csv.gz --out nemo_row.nemo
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
  split: row
  seed: 42
  threads: 0
