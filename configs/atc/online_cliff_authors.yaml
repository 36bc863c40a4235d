# Online CLiFF-map of ATC exactly as the authors' Python code (online-mod) builds it
# (docs/classical.md, "Presets"): the preset sets every option online-mod differs in (isotropic
# bandwidth, absolute mode merge, EM start and stop, kept fit parameters, rounded state, ...).
# Keys written here override the preset. Used by:
#   lhmp build --type online-cliff --config configs/atc/online_cliff_authors.yaml
type: online-cliff
preset: authors_python
sequence:
  time_base: hour_of_day
  utc_offset_h: 9         # ATC local time is UTC+9
  interval_s: 3600
