# The official static feature-grid model MoDGMMFeatureModel (test-bai-cpu/hmpdiff, mod/models.py)
# as lhmp imports it (docs/import-torch.md): a 32 × 32 × 32 feature grid, no time input,
# [x̂, ŷ, f_s] → Linear 128 → ReLU → LayerNorm → Linear 64 → ReLU → LayerNorm → head 6J, J = 3.
# x̂, ŷ ∈ [−1, 1] over the ATC bounds, as that repository's inference feeds it; the class indexes
# its grid as x̂ · (W − 1) (grid_index: unit), so x̂ < 0 or ŷ < 0 extrapolates from the first two
# grid columns or rows. The map is static (time_mode: static): every time of day answers alike.
# Import: lhmp import-torch --checkpoint $LHMP_DATA_DIR/checkpoints/hmpdiff/feature_best.pt
#           --config configs/atc/nemo_feature_static.yaml --out feature_static.nemo
# (Training with it works too, but nothing was tuned for it; its dropout here is lhmp's per-sample
# dropout, while the class drops single features.)
network:
  grid_height: 32
  grid_width: 32
  grid_features: 32
  spatial_hidden: 128
  spatial_out: 64
  time_encoding: none
  components: 3
  dropout: 0.0
  layer_norm: true
  grid_index: unit
normalization:
  bounds: [-60, 80, -40, 20]
  time_mode: static
