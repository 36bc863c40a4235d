# NeMo on the sgan scene biwi_eth (docs/nemo.md): the settings `lhmp train` derives without a config
# for this scene's training persons (docs/nemo.md, "Training without a config"), which scored
# below the earlier per-scene setting on validation persons of every one of the five scenes
# (docs/results/nemo.md, "ETH/UCY: NeMo vs CLiFF"): one static map (a time branch over a few
# minutes learns who walked when), the grid of about 20 samples per cell (19 x 15
# cells), weight decay 8000 / 4958 training samples = 1.614 (within [1, 3]), the Laplacian
# grid smoothness 0.1, whole-sample dropout 0.5 with LayerNorm, no early stopping (the best
# validation epoch of 100 is kept). Bounds: the data extent plus 5 % (at least 1 m), rounded out
# to the metre.
# Changed on validation (experiments/nemo_scene_cv_ethucy.py, seven person folds of the training
# persons): no dropout and no LayerNorm, pooled validation NLL 1.458 -> 1.320 (CLiFF 1.817).
# Second round (the same folds): 5 mixture components instead of 3, pooled validation NLL
# 1.320 -> 1.173.
# Third round (the same folds): 300 epochs instead of 100, pooled validation NLL 1.173 -> 1.124.
# Fourth round (the same folds): a seed ensemble of five networks (seeds 42 to 46, each its own
# validation persons; the map is the mixture of their mixtures), pooled validation NLL
# 1.124 -> 1.018.
# Sixth round: half the weight decay, 1.018 -> 1.003, below the 0.02 the rule asks for.
# Seventh round (the same folds, eth only): a quarter of the weight decay, 1.614 -> 0.4035, pooled
# validation NLL 1.018 -> 0.987 (also tried: half with ten members 0.990, the grid smoothness
# halved 0.996 or doubled 1.026, 1.5 x the cells per side 1.028, 600 epochs 1.012).
# Eighth round (the same folds, eth only): ten members instead of five, 0.987 -> 0.964 (also
# tried: the weight decay halved again 1.010, the grid smoothness halved 0.992).
# Train on the person split (docs/formats.md):
#   lhmp train --config configs/ethucy/nemo_biwi_eth.yaml --data-format sgan --persons train
#     --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/biwi_eth.txt --out nemo_biwi_eth.nemo
network:
  grid_height: 15
  grid_width: 19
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
  bounds: [-9, 16, -5, 15]
  time_mode: static
training:
  epochs: 300
  batch_size: 256
  learning_rate: 0.001
  validation_fraction: 0.1
  split: person
  weight_decay: 0.4035
  grid_smoothness: 0.1
  patience: 0
  seed: 42
  ensemble_members: 10
