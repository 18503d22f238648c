# The dose of rfsg_lr_decay_near05.yaml (rfsg_ppo_64_v3.pt's last step) carried one step further: the STOP label
# within 0.3 m (env.stop_label_distance; success stays at 1 m). 1 -> 0.75 -> 0.5 m gave val SR 0.688 -> 0.738 -> 0.774
# (docs/results.md, session 21). Why: see rfsg_lr_decay_near05.yaml.
base: rfsg_lr_decay.yaml
env:
  stop_label_distance: 0.3
train:
  run_dir: runs/ppo/rfsg_lr_decay_near03
