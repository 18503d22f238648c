# Smoke-scale RFSG of docs/results.md: the same task and budget as baseline_64.yaml, the full method
# (SCA + WDM, self-distillation, scene graph). As the official pipeline, it is fine-tuned from the
# FiLM baseline (`--init-from runs/baseline_64/ckpt/latest.pt`), and its frozen node encoder is the
# baseline's goal stream (`rfsg encoder export --from-checkpoint ... --out runs/baseline_64/node_encoder.pt`).
base: ../rfsg.yaml
env:
  resolution: 64
  num_actions: 4
  min_goal_distance: 1.0
  max_goal_distance: 3.0
  max_steps: 60
  reward: habitat
  success_reward: 10.0
model:
  node_encoder: runs/baseline_64/node_encoder.pt
ppo:
  num_steps: 64
  lr: 5.0e-4
  normalize_advantage: true
  bootstrap_truncation: false
train:
  num_envs: 4
  total_frames: 20000
  checkpoint_interval: 20
  log_interval: 5
  progress: false
  num_threads: 1
  run_dir: runs/rfsg_64
