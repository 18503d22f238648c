# The RFSG PPO run's best val checkpoint (1,500 updates, wip/rfsg_fusion_ppo_wip.pt) carried on by its own recipe
# (rfsg_fusion_film.yaml) for 400 updates with the learning rate decayed linearly from 1e-4 to 0
# (ppo.linear_lr_decay): single checkpoints of the constant-rate run scored 0.54-0.67 on val easy + medium while
# its training SR crept up (docs/results.md, "The PPO fine-tunes carried on"), so a decayed rate should settle
# where the constant one oscillates. Fresh optimiser, the recipe's warm-ups.
base: rfsg_fusion_film.yaml
seed: 110
ppo:
  linear_lr_decay: true
train:
  init_from: rfsg/data/checkpoints/wip/rfsg_fusion_ppo_wip.pt
  total_frames: 204800
  checkpoint_interval: 50
  keep_checkpoints: 20
  run_dir: runs/ppo/rfsg_lr_decay
