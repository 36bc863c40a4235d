# STeF-map of one ETH/UCY scene: 40 s intervals (100 annotation steps). A scene lasts minutes, so
# the 1.5·T ≤ duration rule admits no FreMEn period (T ≥ 604800/100 s = 1.68 h): the map is static
# (each bin predicts its mean). Used by:
#   lhmp build --type stef --config configs/ethucy/stef.yaml --data-format sgan --persons train \
#     --data $LHMP_DATA_DIR/eth_ucy/sgan_format/all_data/biwi_eth.txt --out eth_stef.stef
type: stef
stef:
  cell_size_m: 1.0
  interval_s: 40
  origin_s: 0
  order: 2
  num_periods: 100
  longest_period_s: 604800
  min_duration_factor: 1.5
  radius_m: 1.0
