# NeMo on the sgan scene crowds_zara02 (docs/nemo.md): the settings `lhmp train` derives without a config
# for this scene's training persons (docs/nemo.md, "Training without a config"), which scored
# below the earlier per-scene setting on validation persons of every one of the five scenes
# (docs/results/nemo.md, "ETH/UCY: NeMo vs CLiFF"): one static map (a time branch over a few
# minutes learns who walked when), the grid of about 20 samples per cell (23 x 20
# cells), weight decay 8000 / 8389 training samples = 1.000 (within [1, 3]), the Laplacian
# grid smoothness 0.1, whole-sample dropout 0.5 with LayerNorm, no early stopping (the best
# validation epoch of 100 is kept). Bounds: the data extent plus 5 % (at least 1 m), rounded out
# to the metre.
# Changed on validation (experiments/nemo_scene_cv_ethucy.py, seven person folds of the training
# persons): no dropout and no LayerNorm, pooled validation NLL 2.546 -> 2.498 (CLiFF 3.086).
# Second round (the same folds): 5 mixture components instead of 3, pooled validation NLL
# 2.498 -> 1.526.
# Third round (the same folds): 300 epochs, pooled validation NLL 1.526 -> 1.472 with seed 42, but
# worse with seeds 1-3 (1.500 -> 1.579), so it stays at 100 epochs.
# Fourth round (the same folds): a seed ensemble of five networks (seeds 42 to 46, each its own
# validation persons; the map is the mixture of their mixtures), pooled validation NLL
# 1.526 -> 1.012.
# Fifth round (the same folds): ten members instead of five (seeds 42 to 51), pooled validation
# NLL 1.012 -> 0.935.
# Train on the person split (docs/formats.md):
#   lhmp train --config configs/ethucy/nemo_crowds_zara02.yaml --data-format sgan --persons train
#     --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/crowds_zara02.txt --out nemo_crowds_zara02.nemo
network:
  grid_height: 20
  grid_width: 23
  grid_features: 32
  spatial_hidden: 128
  spatial_out: 64
  time_encoding: siren
  siren_hidden: 128
  siren_omega_first: 30
  siren_omega_hidden: 1
  components: 5
  dropout: 0
  layer_norm: false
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
