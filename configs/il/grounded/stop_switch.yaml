# Issue 22, item 7, arm "+ stop switch": visible STOP, and STOP decided by the supervision head's
# view-match classifier on the fused embedding (model.stop_switch), never by the GRU.
base: visible_stop.yaml
model:
  stop_switch: true
train:
  run_dir: runs/grounded/stop_switch
