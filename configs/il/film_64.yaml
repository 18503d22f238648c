# The FiLM (FGPrompt) baseline trained by DAgger imitation of the shortest-path expert with the
# goal-relative supervision head, on benchmark v1 at 64 px with 4 actions, sized for a 2-core CPU
# (docs/training.md).
# Starts 1-5 m from the goal (easy and medium); 150-step episodes; beta goes 1 -> 0.1 over 300k frames.
base: ../film.yaml
env:
  version: v1
  resolution: 64
  num_actions: 4
  detections: false
  min_goal_distance: 1.0
  max_goal_distance: 5.0
  max_steps: 150
  reward: habitat
  success_reward: 10.0
model:
  supervision: true
ppo:
  num_steps: 64
  num_mini_batch: 2
  ppo_epochs: 2
  lr: 1.0e-3
  max_grad_norm: 1.0
train:
  algo: il
  num_envs: 8
  total_frames: 3000000
  checkpoint_interval: 100
  keep_checkpoints: 5
  log_interval: 5
  progress: false
  num_threads: 2
  rollout_threads: 1
  run_dir: runs/il_film_64_v1
il:
  beta_start: 1.0
  beta_end: 0.1
  beta_frames: 300000
  inflection_weight: 3.0
