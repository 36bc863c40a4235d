# Appendix ablation: a 16×16 feature grid; otherwise configs/atc/nemo.yaml
# (its person split) without its weight decay and parameter averaging: the published training.
network:
  grid_height: 16
  grid_width: 16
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
