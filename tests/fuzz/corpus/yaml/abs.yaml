type: sequence
time_base: absolute
maps:
  - {start: 0, end: 200, file: a.csv}
