# STeF-map of ATC (docs/classical.md): 1 m cells, hourly heading histograms (8 bins), FreMEn order 2 with
# periods 604800/i s (i = 1..100), usable only if 1.5·T ≤ observed duration (one ATC day admits
# T ≤ ~7.3 h). Used by: lhmp build --type stef --config configs/atc/stef.yaml
type: stef
stef:
  cell_size_m: 1.0
  interval_s: 3600
  origin_s: 0             # hourly intervals aligned to whole UTC hours (= whole local hours at UTC+9)
  order: 2
  num_periods: 100
  longest_period_s: 604800
  min_duration_factor: 1.5
  radius_m: 1.0
