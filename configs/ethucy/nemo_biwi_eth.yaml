# NeMo ETH/UCY variant (docs/nemo.md) for the sgan scene biwi_eth: 32×32×32 grid, whole-sample dropout 0.5
# in both branches and before the FiLM tanh, LayerNorm in both branches, linear time over the
# dataset clock. Bounds: the scene's data extent (all_data/biwi_eth.txt) rounded out to the metre.
# Train on the person split (docs/formats.md):
#   lhmp train --config configs/ethucy/nemo_biwi_eth.yaml --data-format sgan --persons train
#     --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/biwi_eth.txt --out nemo_biwi_eth.nemo
network:
  grid_height: 32
  grid_width: 32
  grid_features: 32
  spatial_hidden: 128
  spatial_out: 64
  time_encoding: siren
  siren_hidden: 128
  siren_omega_first: 30
  siren_omega_hidden: 1
  components: 3
  dropout: 0.5
  layer_norm: true
normalization:
  bounds: [-8, 15, -4, 14]
  time_mode: linear
training:
  epochs: 100
  batch_size: 256
  learning_rate: 0.001
  validation_fraction: 0.1
  split: person
  seed: 42
