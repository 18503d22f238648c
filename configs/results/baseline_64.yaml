# Smoke-scale FiLM baseline of docs/results.md, sized for a 2-core CPU and ~30 minutes (80k frames): the train
# split at 64 px, 4 actions, starts 1-3 m from the goal, 60-step episodes treated as terminal, the
# habitat reward with a 10-point success bonus. Not the paper's budget (1e9 frames on GPUs).
base: ../film.yaml
env:
  resolution: 64
  num_actions: 4
  min_goal_distance: 1.0
  max_goal_distance: 3.0
  max_steps: 60
  reward: habitat
  success_reward: 10.0
  detections: false
ppo:
  num_steps: 64
  lr: 5.0e-4
  normalize_advantage: true
  bootstrap_truncation: false
train:
  num_envs: 4
  total_frames: 80000
  checkpoint_interval: 20
  log_interval: 5
  progress: false
  num_threads: 1
  run_dir: runs/baseline_64
