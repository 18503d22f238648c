# The CPU recipe's third stage for FiLM: DAgger continued from the shipped snapshot
# (rfsg/data/checkpoints/film_pt_il_64_v1.pt: view-pair pretraining, then 230k DAgger frames) for
# 102,400 more frames with beta held at 0.5. configs/il/rfsg_64_from_film.yaml gives the full method
# the same start and the same budget, so the two rows of docs/results.md differ only in the method.
base: film_64_pretrained.yaml
train:
  init_from: rfsg/data/checkpoints/film_pt_il_64_v1.pt
  init_keep_actions: true
  init_reset_critic: false
  total_frames: 102400
  checkpoint_interval: 25
  keep_checkpoints: 20
  run_dir: runs/il_film_64_cont
il:
  beta_start: 0.5
  beta_end: 0.5
  beta_frames: 1
