# The dose of rfsg_lr_decay_near05.yaml, at 0.75 m: rfsg_lr_decay.yaml with the switch's STOP label positive only
# within 0.75 m (env.stop_label_distance; the success distance stays 1 m). Why: see rfsg_lr_decay_near05.yaml.
base: rfsg_lr_decay.yaml
env:
  stop_label_distance: 0.75
train:
  run_dir: runs/ppo/rfsg_lr_decay_near075
