# NeMo on the sgan scene crowds_zara02 (docs/nemo.md), the regularised ETH/UCY setting chosen on validation
# persons by scripts/nemo_sweep.py (docs/results/nemo.md, "Regularisation sweep"; candidate
# static_g16_smooth1_wd): one static map (a time branch over a few minutes learns who walked when),
# a 16×16×32 grid with the Laplacian smoothness penalty 0.1 and weight decay 0.1, whole-sample
# dropout 0.5 and LayerNorm as the published ETH/UCY variant. The published variant itself (32×32,
# linear time, no penalty) is the sweep's candidate `shipped`. Bounds: the scene's data extent
# (all_data/crowds_zara02.txt) rounded out to the metre.
# Train on the person split (docs/formats.md):
#   lhmp train --config configs/ethucy/nemo_crowds_zara02.yaml --data-format sgan --persons train
#     --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/crowds_zara02.txt --out nemo_crowds_zara02.nemo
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
  dropout: 0.5
  layer_norm: true
normalization:
  bounds: [-1, 16, -1, 14]
  time_mode: static
training:
  epochs: 100
  batch_size: 256
  learning_rate: 0.001
  validation_fraction: 0.1
  split: person
  weight_decay: 0.1
  grid_smoothness: 0.1
  seed: 42
