# The CPU recipe's RL stage (PIRLNav: BC -> RL): PPO fine-tuning of the shipped FiLM DAgger snapshot on the
# same task. The critic trained during DAgger (regressed on GAE returns) is kept; the first 8 updates
# train only the critic, then the learning rate ramps up over 16 updates. The reward is habitat's
# (progress + 10 for success - 0.01 per step), so a STOP away from the goal costs the success bonus:
# what imitation of the shortest-path expert does not teach (docs/results.md, "Why the agents stop").
base: ../il/film_64_continue.yaml
ppo:
  lr: 1.0e-4
  critic_warmup_updates: 8
  lr_warmup_updates: 16
  normalize_advantage: true
  entropy_coef: 0.01
  max_grad_norm: 0.5
train:
  algo: ppo
  init_from: rfsg/data/checkpoints/film_pt_il_64_v1.pt
  init_keep_actions: true
  init_reset_critic: false
  total_frames: 76800
  run_dir: runs/ppo_film_64
