# Component ablation, row 2: + SCA + WDM fusion. See pretrain_baseline.yaml.
base: il_baseline.yaml
model:
  fusion: rfsg
train:
  init_from: runs/ablation/pretrain_fusion/ckpt/latest.pt
  run_dir: runs/ablation/il_fusion
