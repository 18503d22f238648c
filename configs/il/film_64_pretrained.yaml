# The CPU recipe's second stage: DAgger from the view-pair pretrained FiLM encoder
# (rfsg pretrain --config configs/pretrain/film_64.yaml; docs/training.md). The GRU and heads start
# fresh, the encoder and goal-relative head from the pretraining; a lower learning rate keeps the
# pretrained encoder while the fresh GRU and heads settle. beta holds at 0.5 after 150k frames.
base: film_64.yaml
ppo:
  lr: 5.0e-4
train:
  init_from: runs/pretrain_film_64/ckpt/latest.pt
  run_dir: runs/il_film_64_pt
  checkpoint_interval: 50
  keep_checkpoints: 100
il:
  beta_start: 1.0
  beta_end: 0.5
  beta_frames: 150000
