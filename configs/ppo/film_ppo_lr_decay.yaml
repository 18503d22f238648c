# The shipped FiLM agent carried on by its own recipe (film_v2_moves_il.yaml) for 400 updates with the learning
# rate decayed linearly from 1e-4 to 0 (ppo.linear_lr_decay), where the gain flattened at the constant rate
# (2,000 -> 2,400 updates held SR at 0.687; docs/results.md, "PPO fine-tuning on the agent's own states"); listed
# as untried in "What is left". From film_ppo_64_v1.pt, fresh optimiser, the recipe's warm-ups.
base: film_v2_moves_il.yaml
seed: 109
ppo:
  linear_lr_decay: true
train:
  init_from: rfsg/data/checkpoints/film_ppo_64_v1.pt
  total_frames: 204800
  checkpoint_interval: 50
  keep_checkpoints: 20
  run_dir: runs/ppo/film_ppo_lr_decay
