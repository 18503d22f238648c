# rfsg_lr_decay.yaml (rfsg_ppo_64_v2.pt's run) with the switch's STOP label positive only within 0.5 m
# (env.stop_label_distance; the success distance stays 1 m): v2's wrong STOPs on val sit just outside the radius
# (median 1.51 m, 73% inside 2 m) and the STOP-off arm's at 1.05-1.29 m, so a switch that fires on the radius
# errs across it. A label inside the radius puts its errors inside. The PPO counterpart of session 10's
# recalibration on first-step pairs (film_v2_switch_05.yaml), which taught the head negatives the agent never meets.
base: rfsg_lr_decay.yaml
env:
  stop_label_distance: 0.5
train:
  run_dir: runs/ppo/rfsg_lr_decay_near05
