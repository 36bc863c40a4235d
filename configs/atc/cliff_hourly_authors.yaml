# Hourly CLiFF-maps of ATC exactly as the authors' Python code (online-mod, build type
# "interval") fits them: one batch map per local hour (UTC+9) with the authors_python preset
# (docs/classical.md, "Presets"). Keys written here override the preset. Used by:
#   lhmp build --type cliff --config configs/atc/cliff_hourly_authors.yaml
type: cliff
preset: authors_python
sequence:
  time_base: hour_of_day
  utc_offset_h: 9
  interval_s: 3600
