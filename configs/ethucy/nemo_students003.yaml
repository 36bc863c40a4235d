# NeMo on the sgan scene students003 (docs/nemo.md): the settings `lhmp train` derives without a config
# for this scene's training persons (docs/nemo.md, "Training without a config"), which scored
# below the earlier per-scene setting on validation persons of every one of the five scenes
# (docs/results/nemo.md, "ETH/UCY: NeMo vs CLiFF"): one static map (a time branch over a few
# minutes learns who walked when), the grid of about 20 samples per cell (31 x 28
# cells), weight decay 8000 / 16282 training samples = 1.000 (within [1, 3]), the Laplacian
# grid smoothness 0.1, whole-sample dropout 0.5 with LayerNorm, no early stopping (the best
# validation epoch of 100 is kept). Bounds: the data extent plus 5 % (at least 1 m), rounded out
# to the metre.
# Second round (the same folds): 5 mixture components instead of 3, pooled validation NLL
# 1.810 -> 1.747.
# Fourth round (the same folds): a seed ensemble of five networks (seeds 42 to 46, each its own
# validation persons; the map is the mixture of their mixtures), pooled validation NLL
# 1.747 -> 1.677.
# Fifth round (the same folds): ten members instead of five (seeds 42 to 51), pooled validation
# NLL 1.677 -> 1.656.
# Train on the person split (docs/formats.md):
#   lhmp train --config configs/ethucy/nemo_students003.yaml --data-format sgan --persons train
#     --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/students003.txt --out nemo_students003.nemo
network:
  grid_height: 28
  grid_width: 31
  grid_features: 32
  spatial_hidden: 128
  spatial_out: 64
  time_encoding: siren
  siren_hidden: 128
  siren_omega_first: 30
  siren_omega_hidden: 1
  components: 5
  dropout: 0.5
  layer_norm: true
normalization:
  bounds: [-2, 17, -2, 15]
  time_mode: static
training:
  epochs: 100
  batch_size: 256
  learning_rate: 0.001
  validation_fraction: 0.1
  split: person
  weight_decay: 1.000
  grid_smoothness: 0.1
  patience: 0
  seed: 42
  ensemble_members: 10
