# CLiFF-map of one ETH/UCY scene (docs/classical.md): one static map from all training persons of
# the scene (person split, docs/formats.md). Used by:
#   lhmp build --type cliff --config configs/ethucy/cliff.yaml --data-format sgan --persons train \
#     --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/biwi_eth.txt --out eth_cliff.lhmp
type: cliff
cliff:
  grid_step_m: 1.0
  radius_m: 1.0
  min_samples: 3
  min_cluster_size: 5
  min_variance: 1.0e-4
  max_condition: 1.0e10
  mean_shift: {tolerance: 1.0e-5, max_iterations: 100, merge_distance: 1.0, valley_ratio: 0.5, bin_fraction: 0.125, seed_bin_width: 2.0}
  em: {tolerance: 1.0e-5, max_iterations: 100}
