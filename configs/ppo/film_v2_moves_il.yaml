# film_v2_moves.yaml with the imitation term on the rollout's own states (ppo.il_coef, rfsg.rl.il.ImitationPPO):
# without it the fine-tune drifted within tens of updates (move entropy 0.90 -> 0.55, training SR 0.42 -> 0.22
# by update 70; docs/results.md, "PPO fine-tuning from film_grounded_64_v2").
base: film_v2_moves.yaml
ppo:
  il_coef: 0.5
train:
  run_dir: runs/ppo/film_v2_moves_il
