# Component ablation, row 3: + self-distillation. See pretrain_baseline.yaml.
base: il_fusion.yaml
model:
  distill: true
  distill_loss: cosine
train:
  init_from: runs/ablation/pretrain_fusion_distill/ckpt/latest.pt
  run_dir: runs/ablation/il_fusion_distill
