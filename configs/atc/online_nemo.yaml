# Online NeMo on ATC (docs/nemo.md, "Online updates"): each new hour updates the model trained on the
# hours before it, on the new hour's recordings and a balanced replay buffer of the earlier ones.
# The values are the built-in defaults, chosen on held-out persons of the train files, except
# ema_decay (built-in 0 = off): parameter averaging from the model being updated, 0.99 chosen on the
# held-out persons against 0, 0.995 and 0.999 once the base model and the retrains average too
# (gap to retraining on validation +0.057 -> +0.035; docs/nemo.md, "Online updates"), and
# weight_decay (built-in 0 = off): 0.03, chosen on the same held-out persons with ema_decay 0.99
# (validation gap to retraining: 0 +0.035, 0.01 (the base model's own) +0.024, 0.03 +0.018, 0.1
# +0.022; 0.01 with 12 epochs +0.029, a 60 000-sample replay +0.049), and the learning rate with
# its schedule (built-in 1e-3, constant): 3e-3 falling by half a cosine to 0 over the update's
# steps, chosen on the same held-out persons against the cosine at 1e-3 and 2e-3, the cosine at
# 2e-3 with a 40 000-sample replay and 2e-3 constant with a 40 000-sample replay (validation gap
# to retraining +0.018 -> +0.005, forgetting at most +0.003; docs/nemo.md, "Fifth round").
# spatial: extrapolate (built-in refuse): every ATC hour has samples up to 4.6 m beyond the published
# bounds' y_max = 20 (0.07-0.44 % of its train file; y reaches 24.6), and the base model
# (configs/atc/nemo.yaml) was trained on its hour's samples where they lie, the feature grid
# extrapolating beyond its edge: the updates train them the same way (the protocol's results as
# before the key existed).
#   lhmp update --map nemo_9.nemo --config configs/atc/online_nemo.yaml
#     --data $LHMP_DATA_DIR/atc/trajectories_20121024_1hz/atc-1024-10_train.csv.gz --out nemo_10.nemo
update:
  epochs: 8
  batch_size: 256
  learning_rate: 3.0e-3
  lr_schedule: cosine
  lr_min_fraction: 0
  replay_size: 20000
  penalty_weight: 0
  ema_decay: 0.99
  weight_decay: 0.03
  validation_fraction: 0.1
  seed: 42
  threads: 0
  linear_time: refuse
  spatial: extrapolate
