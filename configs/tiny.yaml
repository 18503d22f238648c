# The learning-test task (tests/rl/test_learning.py): two-room scenes, starts 1.0-1.1 m from the
# goal (just outside the 1 m success radius, so STOP at once never succeeds), 8-step episodes, 64 px,
# the FiLM baseline without distillation or scene graph. 10k frames: ~3 minutes on 2 idle CPU cores.
env:
  resolution: 64
  min_rooms: 2
  max_rooms: 2
  min_goal_distance: 1.0
  max_goal_distance: 1.1
  max_steps: 8
  num_actions: 4
  detections: false
  reward: habitat
  success_reward: 10.0
model:
  fusion: film
  distill: false
  scene_graph: false
ppo:
  num_steps: 32
  num_mini_batch: 2
  lr: 1.0e-3
  normalize_advantage: true
  # The 8-step limit is part of this task: treat it as terminal, or the bootstrapped value keeps
  # "never STOP" looking as good as stopping at the goal (measured: the policy stops calling STOP).
  bootstrap_truncation: false
train:
  num_envs: 4
  total_frames: 10000
  num_threads: 1
  log_interval: 5
  checkpoint_interval: 1000
