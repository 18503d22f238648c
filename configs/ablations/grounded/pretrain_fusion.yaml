# Component ablation, row 2's pretraining: SCA + WDM fusion (fresh: the snapshot is FiLM). See pretrain_baseline.yaml.
base: pretrain_baseline.yaml
model:
  fusion: rfsg
train:
  run_dir: runs/ablation/pretrain_fusion
