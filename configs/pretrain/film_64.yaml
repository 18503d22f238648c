# Goal-relative pretraining of the FiLM encoder on rendered view pairs of benchmark v1 (64 px), the
# first stage of the CPU recipe: rfsg pretrain, then rfsg train --config configs/il/film_64.yaml
# --init-from runs/pretrain_film_64/ckpt/latest.pt (docs/training.md).
base: ../il/film_64.yaml
train:
  run_dir: runs/pretrain_film_64
  keep_checkpoints: 3
  num_threads: 2
pretrain:
  scenes: 400
  val_scenes: 40
  goals_per_scene: 12
  near_per_goal: 4
  far_per_scene: 64
  steps: 4000
