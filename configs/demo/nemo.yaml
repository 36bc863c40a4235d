# The published NeMo main model on ATC (docs/nemo.md): 64×64×32 grid, SIREN time branch with FiLM,
# J = 3, time of day (UTC seconds, as the official code), bounds x [−60, 80], y [−40, 20] m.
# The demo's NeMo: the published ATC model (configs/atc/nemo.yaml without its weight decay and
# parameter averaging: the published training), trained for 30 epochs on the shipped 20:00 hour
# (data/atc/atc-1024-20_train.csv.gz, 10 833 samples). Used by scripts/demo.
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
  epochs: 30
  batch_size: 256
  learning_rate: 0.001
  beta1: 0.9
  beta2: 0.999
  epsilon: 1.0e-8
  validation_fraction: 0.1
  split: person
  seed: 42
  threads: 0
