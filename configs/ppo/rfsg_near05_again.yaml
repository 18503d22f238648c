# A second decayed-rate cycle for the shipped RFSG agent: rfsg_lr_decay_near05.yaml (rfsg_ppo_64_v3.pt's run, the
# STOP label within 0.5 m) carried on from rfsg_ppo_64_v3.pt itself, the rate decayed linearly from half the
# first cycle's (5e-5) to 0, with a fresh seed. The first cycle's decayed rate settled where the constant rate
# oscillated (docs/results.md, session 19); this asks whether a second, gentler one settles further.
base: rfsg_lr_decay_near05.yaml
seed: 111
ppo:
  lr: 5.0e-5
train:
  init_from: rfsg/data/checkpoints/rfsg_ppo_64_v3.pt
  run_dir: runs/ppo/rfsg_near05_again
