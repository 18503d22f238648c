# The shipped FiLM agent carried on by its own recipe (film_v2_moves_il.yaml) with the imitation term halved
# (ppo.il_coef 0.5 -> 0.25): the term keeps the moves near the shortest-path expert's, whose turns point at goals
# the agent has not seen, and the 2,000 -> 2,400-update continuation at 0.5 held SR (0.687 -> 0.687, three seeds)
# with SPL 0.50 -> 0.46 (docs/results.md, "PPO fine-tuning on the agent's own states"). Listed as untried in
# "What is left". 400 updates from film_ppo_64_v1.pt.
base: film_v2_moves_il.yaml
seed: 108
ppo:
  il_coef: 0.25
train:
  init_from: rfsg/data/checkpoints/film_ppo_64_v1.pt
  total_frames: 204800
  checkpoint_interval: 50
  keep_checkpoints: 20
  run_dir: runs/ppo/film_ppo_il025
