# The imitation learning test (tests/rl/test_learning.py): two-room scenes, starts 1.0-1.5 m from
# the goal, 12-step episodes, 64 px, the FiLM baseline, learnt by DAgger from the shortest-path
# expert (which stops 0.8 m from the goal, inside the 1 m success radius) with the goal-relative
# supervision head. configs/tiny_ppo.yaml is the same task and budget for PPO.
base: tiny.yaml
env:
  max_goal_distance: 1.5
  max_steps: 12
  expert_stop_distance: 0.8
model:
  supervision: true
ppo:
  ppo_epochs: 2
  max_grad_norm: 1.0
train:
  algo: il
  total_frames: 4096
il:
  beta_start: 1.0
  beta_end: 0.0
  beta_frames: 2048
