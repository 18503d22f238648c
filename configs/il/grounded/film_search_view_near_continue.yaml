# Session 13's run: film_search_view_near.yaml trained on from its 81,920-frame snapshot
# (rfsg/data/checkpoints/wip/film_search_view_near_wip.pt, card beside it) for 245,760 more frames, a new
# seed; the optimiser state starts fresh. About 80 minutes on 2 vCPUs alone. Then measure it as
# benchmarks/search_view_comparison.sh does, against film_grounded_64_v2 on val, before any test run.
# Measured (4,396 s): SR +0.04 [-0.05, +0.12], SPL -0.07 [-0.12, -0.01] against v2, paired over three
# seeds of the sampled moves; not shipped (docs/results.md).
base: film_search_view_near.yaml
seed: 103
train:
  init_from: rfsg/data/checkpoints/wip/film_search_view_near_wip.pt
  total_frames: 245760
  run_dir: runs/grounded/film_search_view_near_continue
