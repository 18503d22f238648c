# Component ablation, rows 3 and 4's pretraining: fusion + self-distillation (rfsg pretrain trains no scene
# graph: row 4 adds it in DAgger, il_full.yaml). See pretrain_baseline.yaml.
base: pretrain_fusion.yaml
model:
  distill: true
  distill_loss: cosine
train:
  run_dir: runs/ablation/pretrain_fusion_distill
