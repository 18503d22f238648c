# The full method: SCA + WDM fusion (Eqs. 1-7), self-distillation (Eqs. 8-10) and the per-environment
# image scene graph (Eqs. 11-15). See docs/model.md.
model:
  fusion: rfsg
  distill: true
  distill_loss: cosine        # mse = the official code's loss
  scene_graph: true
  graph_nodes: 16
  # The frozen node encoder: a file from `rfsg encoder export --from-checkpoint C --out PATH`
  # (e.g. from a trained configs/film.yaml run). null = frozen seeded random ResNet9 (quick start).
  node_encoder: null
