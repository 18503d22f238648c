# Component ablation, row 1 (FGPrompt): 81,920 DAgger frames by the grounded recipe (visible STOP, the
# stop switch, the critic kept, beta 0.5, lr 3e-4) from its pretraining. See pretrain_baseline.yaml.
base: ../../il/grounded/shared_view.yaml
train:
  init_from: runs/ablation/pretrain_baseline/ckpt/latest.pt
  total_frames: 81920
  checkpoint_interval: 40
  num_threads: 2
  run_dir: runs/ablation/il_baseline
