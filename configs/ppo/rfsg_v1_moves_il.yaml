# The RFSG agent's PPO fine-tune, by film_v2_moves_il.yaml's recipe: rfsg_grounded_64_v1.pt on its own states,
# rollouts as it is evaluated (greedy STOP at the switch's 0.5, chosen on val with sampled moves; moves drawn),
# PPO on the moves only plus the imitation term (ppo.il_coef). Reward: habitat's (progress + 10 for success
# - 0.01 per step), 150-step training episodes of 1-5 m.
base: ../il/grounded/rfsg_shared_view_continue.yaml
seed: 104
model:
  stop_threshold: 0.5
ppo:
  sample_moves: true
  il_coef: 0.5
  lr: 1.0e-4
  critic_warmup_updates: 4
  lr_warmup_updates: 8
  normalize_advantage: true
  entropy_coef: 0.01
  max_grad_norm: 0.5
train:
  algo: ppo
  # retired in session 16 (rfsg_ppo_64_v1.pt beats it): git show 16c4826:rfsg/data/checkpoints/rfsg_grounded_64_v1.pt
  # > rfsg/data/checkpoints/rfsg_grounded_64_v1.pt restores it
  init_from: rfsg/data/checkpoints/rfsg_grounded_64_v1.pt
  init_reset_critic: false
  total_frames: 409600
  checkpoint_interval: 40
  keep_checkpoints: 12
  run_dir: runs/ppo/rfsg_v1_moves_il
