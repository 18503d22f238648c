# PPO on the task and frame budget of configs/tiny_il.yaml (the baseline of the IL learning test).
base: tiny.yaml
env:
  max_goal_distance: 1.5
  max_steps: 12
train:
  total_frames: 4096
