# rfsg_fusion_from_film.yaml's fit carried on for 1,500 steps with the goal-relative head's outputs (whose
# STOP logit is the switch) among the targets: at 3,000 steps the fused embedding had R^2 0.95 against
# FiLM's, and the agent made twice the FiLM agent's wrong STOPs (val easy + medium, docs/results.md).
base: rfsg_fusion_from_film.yaml
train:
  init_from: runs/pretrain_rfsg_fusion_from_film/ckpt/ckpt.0003000.pt
  num_threads: 1
  run_dir: runs/pretrain_rfsg_fusion_from_film_heads
pretrain:
  fusion_teacher: rfsg/data/checkpoints/film_ppo_64_v1.pt
  steps: 1500
  lr: 5.0e-4
  warmup_steps: 20
