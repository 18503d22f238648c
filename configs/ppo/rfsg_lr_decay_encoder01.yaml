# rfsg_lr_decay.yaml with the encoder's learning rate at a tenth of the core's and heads' (ppo.encoder_lr_scale):
# PPO costs the STOP switch discrimination, RFSG's most (docs/results.md, "The STOP switch on the same frames"),
# and the switch reads the encoder that PPO trains for the moves. Same start, seed and decay as rfsg_lr_decay.yaml,
# so the two runs differ in the encoder's rate only.
base: rfsg_lr_decay.yaml
ppo:
  encoder_lr_scale: 0.1
train:
  run_dir: runs/ppo/rfsg_lr_decay_encoder01
