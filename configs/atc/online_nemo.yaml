# Online NeMo on ATC (docs/nemo.md, "Online updates"): each new hour updates the model trained on the
# hours before it, on the new hour's recordings and a balanced replay buffer of the earlier ones.
# The values are the built-in defaults, chosen on held-out persons of the train files.
#   lhmp update --map nemo_9.nemo --config configs/atc/online_nemo.yaml
#     --data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/atc-1024-10_train.csv.gz --out nemo_10.nemo
update:
  epochs: 8
  batch_size: 256
  learning_rate: 1.0e-3
  replay_size: 20000
  penalty_weight: 0
  validation_fraction: 0.1
  seed: 42
  threads: 0
  linear_time: refuse
