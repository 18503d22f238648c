# Issue 22, the search failure: PPO fine-tuning of film_grounded_64_v2 on its own states, acting as it is
# evaluated (ppo.sample_moves: STOP the stop switch's greedy decision, moves drawn). PPO trains the moves
# only, so STOP cannot be unlearned wholesale as in configs/ppo/film_64_finetune.yaml; the switch keeps
# its supervision loss. Reward: habitat's (progress + 10 for success - 0.01 per step), 150-step training
# episodes of 1-5 m. The DAgger-trained critic is kept, warmed for 4 updates; lr ramps over 8 more.
base: ../il/grounded/film_continue_v2.yaml
seed: 104
ppo:
  sample_moves: true
  lr: 1.0e-4
  critic_warmup_updates: 4
  lr_warmup_updates: 8
  normalize_advantage: true
  entropy_coef: 0.01
  max_grad_norm: 0.5
train:
  algo: ppo
  init_from: rfsg/data/checkpoints/film_grounded_64_v2.pt
  init_reset_critic: false
  total_frames: 409600
  checkpoint_interval: 40
  keep_checkpoints: 12
  run_dir: runs/ppo/film_v2_moves
