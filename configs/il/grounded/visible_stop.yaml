# Issue 22, item 7, arm "+ visible STOP": the expert turns to the goal view's heading (within 15 deg,
# half a turn) before it STOPs, the STOP bit is a view match (1 m, 30 deg), and 15% of the episodes
# start inside the success distance at a random heading, so the expert turns before it STOPs.
base: today.yaml
env:
  stop_label_angle: 30.0
  expert_stop_heading: 15.0
  near_start_fraction: 0.15
train:
  run_dir: runs/grounded/visible_stop
