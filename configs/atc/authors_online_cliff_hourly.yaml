# The original authors' 12 hourly online CLiFF-maps of ATC 2012-10-24 as one time-indexed MoD.
# Each map answers the test samples of its local (UTC+9) hour: atc_1024_H_H+1.csv covers [H, H+1).
# Built by the authors' online-mod code from the hourly train files (including the 12:00 train
# file that the recordings installed by scripts/get-data lack). Paths start at the data location
# (${LHMP_DATA_DIR}, docs/data.md); scripts/get-data installs the files there.
type: sequence
time_base: hour_of_day
utc_offset_h: 9
maps:
  - {start: 9, end: 10, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_9_10.csv", format: cliff-python-csv}
  - {start: 10, end: 11, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_10_11.csv", format: cliff-python-csv}
  - {start: 11, end: 12, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_11_12.csv", format: cliff-python-csv}
  - {start: 12, end: 13, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_12_13.csv", format: cliff-python-csv}
  - {start: 13, end: 14, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_13_14.csv", format: cliff-python-csv}
  - {start: 14, end: 15, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_14_15.csv", format: cliff-python-csv}
  - {start: 15, end: 16, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_15_16.csv", format: cliff-python-csv}
  - {start: 16, end: 17, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_16_17.csv", format: cliff-python-csv}
  - {start: 17, end: 18, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_17_18.csv", format: cliff-python-csv}
  - {start: 18, end: 19, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_18_19.csv", format: cliff-python-csv}
  - {start: 19, end: 20, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_19_20.csv", format: cliff-python-csv}
  - {start: 20, end: 21, file: "${LHMP_DATA_DIR}/atc/mods/online_cliff_20121024_hourly/atc_1024_20_21.csv", format: cliff-python-csv}
