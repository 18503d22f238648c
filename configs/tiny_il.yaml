# The imitation learning test (tests/rl/test_learning.py): benchmark v1, starts 1.0-2.0 m from the
# goal, 40-step episodes, 64 px, 4 actions, the FiLM baseline, learnt by DAgger from the
# shortest-path expert with the goal-relative supervision head. configs/tiny_ppo.yaml is PPO on the
# same task and frame budget.
base: film.yaml
env:
  version: v1
  resolution: 64
  num_actions: 4
  detections: false
  min_goal_distance: 1.0
  max_goal_distance: 2.0
  max_steps: 40
  reward: habitat
  success_reward: 10.0
model:
  supervision: true
ppo:
  num_steps: 32
  num_mini_batch: 2
  ppo_epochs: 2
  lr: 1.0e-3
  max_grad_norm: 1.0
train:
  algo: il
  num_envs: 4
  total_frames: 16384
  num_threads: 2
  rollout_threads: 1
  log_interval: 8
  checkpoint_interval: 1000
  progress: false
il:
  beta_start: 1.0
  beta_end: 0.0
  beta_frames: 8192
