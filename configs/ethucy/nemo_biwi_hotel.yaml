# NeMo on the sgan scene biwi_hotel (docs/nemo.md): the settings `lhmp train` derives without a config
# for this scene's training persons (docs/nemo.md, "Training without a config"), which scored
# below the earlier per-scene setting on validation persons of every one of the five scenes
# (docs/results/nemo.md, "ETH/UCY: NeMo vs CLiFF"): one static map (a time branch over a few
# minutes learns who walked when), the grid of about 20 samples per cell (14 x 23
# cells), weight decay 8000 / 5919 training samples = 1.352 (within [1, 3]), the Laplacian
# grid smoothness 0.1, whole-sample dropout 0.5 with LayerNorm, no early stopping (the best
# validation epoch of 100 is kept). Bounds: the data extent plus 5 % (at least 1 m), rounded out
# to the metre.
# Changed on validation (experiments/nemo_scene_cv_ethucy.py, seven person folds of the training
# persons): dropout 0.2 instead of 0.5, pooled validation NLL 0.278 -> 0.239 (CLiFF 1.677).
# Second round (the same folds): 5 mixture components instead of 3, pooled validation NLL
# 0.239 -> -0.056.
# Third round (the same folds): 300 epochs instead of 100, pooled validation NLL -0.056 -> -0.172.
# Fourth round (the same folds): a seed ensemble of five networks (seeds 42 to 46, each its own
# validation persons; the map is the mixture of their mixtures), pooled validation NLL
# -0.172 -> -0.230.
# Fifth round (the same folds): ten members instead of five (seeds 42 to 51), pooled validation
# NLL -0.230 -> -0.257.
# Sixth round (the same folds): half the weight decay (1.352 -> 0.676), pooled validation NLL
# -0.257 -> -0.320.
# Train on the person split (docs/formats.md):
#   lhmp train --config configs/ethucy/nemo_biwi_hotel.yaml --data-format sgan --persons train
#     --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/biwi_hotel.txt --out nemo_biwi_hotel.nemo
network:
  grid_height: 23
  grid_width: 14
  grid_features: 32
  spatial_hidden: 128
  spatial_out: 64
  time_encoding: siren
  siren_hidden: 128
  siren_omega_first: 30
  siren_omega_hidden: 1
  components: 5
  dropout: 0.2
  layer_norm: true
normalization:
  bounds: [-5, 6, -12, 6]
  time_mode: static
training:
  epochs: 300
  batch_size: 256
  learning_rate: 0.001
  validation_fraction: 0.1
  split: person
  weight_decay: 0.676
  grid_smoothness: 0.1
  patience: 0
  seed: 42
  ensemble_members: 10
