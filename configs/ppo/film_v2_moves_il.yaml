# film_v2_moves.yaml with the imitation term on the rollout's own states (ppo.il_coef, rfsg.rl.il.ImitationPPO):
# without it the moves sharpened within tens of updates (move entropy 0.92 -> 0.60 by update 75; docs/results.md,
# "PPO fine-tuning on the agent's own states"). Trained to 2,400 updates by benchmarks/ppo_finetune.sh; film_ppo_64_v1.pt is the 2,000-update checkpoint.
base: film_v2_moves.yaml
ppo:
  il_coef: 0.5
train:
  run_dir: runs/ppo/film_v2_moves_il
