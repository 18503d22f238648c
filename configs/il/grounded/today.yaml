# Issue 22, item 7: the fixed-budget comparison, arm "today's recipe". DAgger from the shipped FiLM
# snapshot (film_pt_il_64_v1.pt) with the labels it was trained on: the expert STOPs at any heading,
# the supervision head's STOP bit ignores the heading. Every arm: the same init, frames, seeds, beta.
base: ../film_64.yaml
env:
  stop_label_angle: 180.0
  expert_stop_heading: 0.0
  near_start_fraction: 0.0
ppo:
  lr: 3.0e-4
train:
  init_from: rfsg/data/checkpoints/film_pt_il_64_v1.pt
  init_keep_actions: true
  total_frames: 40960
  checkpoint_interval: 20
  keep_checkpoints: 2
  num_threads: 1
  run_dir: runs/grounded/today
il:
  beta_start: 0.5
  beta_end: 0.5
  beta_frames: 0
