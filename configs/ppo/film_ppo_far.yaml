# The shipped FiLM agent (film_ppo_64_v1.pt) fine-tuned on by the same recipe (film_v2_moves_il.yaml) on the
# goals it never trained on: its PPO episodes were 1-5 m with 150 steps, the benchmark's hard episodes are
# 5-10 m (test hard SR 0.44, against 0.78 easy). Here 1-10 m goals and 300-step training episodes.
base: film_v2_moves_il.yaml
seed: 106
env:
  max_goal_distance: 10.0
  max_steps: 300
train:
  init_from: rfsg/data/checkpoints/film_ppo_64_v1.pt
  total_frames: 1024000
  run_dir: runs/ppo/film_ppo_far
