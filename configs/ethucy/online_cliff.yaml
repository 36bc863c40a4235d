# Online CLiFF-map of one ETH/UCY scene: one batch per 200 s of the scene's clock (500 annotation
# steps of 0.4 s); the map after each batch answers that batch's interval. Used by:
#   lhmp build --type online-cliff --config configs/ethucy/online_cliff.yaml --data-format sgan \
#     --persons train --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/biwi_eth.txt --out eth_online.yaml
type: online-cliff
cliff:
  grid_step_m: 1.0
  radius_m: 1.0
  min_samples: 3
  min_cluster_size: 5
  min_variance: 1.0e-4
  max_condition: 1.0e10
  mean_shift: {tolerance: 1.0e-5, max_iterations: 100, merge_distance: 1.0, valley_ratio: 0.5, bin_fraction: 0.125, seed_bin_width: 2.0}
  em: {tolerance: 1.0e-5, max_iterations: 100}
online:
  decay: 0.5
  novelty_threshold: 0.1
  min_eigenvalue: 1.0e-6
sequence:
  time_base: absolute
  interval_s: 200
  origin_s: 0
