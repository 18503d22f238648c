# The CPU recipe's second stage: DAgger from the view-pair pretrained FiLM encoder
# (rfsg pretrain --config configs/pretrain/film_64.yaml; docs/training.md). Encoder, goal-relative
# head, GRU and actor start from the pretraining (which trained each pair as an episode's first
# step), the critic fresh; a lower learning rate keeps the pretrained encoder while the recurrent part
# learns longer episodes. beta holds at 0.5 after 150k frames.
base: film_64.yaml
ppo:
  lr: 5.0e-4
train:
  init_from: runs/pretrain_film_64/ckpt/latest.pt
  init_keep_actions: true
  run_dir: runs/il_film_64_pt
  checkpoint_interval: 50
  keep_checkpoints: 100
il:
  beta_start: 1.0
  beta_end: 0.5
  beta_frames: 150000
