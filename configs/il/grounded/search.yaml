# Issue 22, item 7, arm "+ searching expert": as the best STOP arm, with labels from the searching
# expert (env.expert=search): until the goal position has been in view it scans rooms and walks to
# frontiers, so the student is never asked to turn towards a goal it has not seen.
base: stop_switch.yaml
env:
  expert: search
train:
  run_dir: runs/grounded/search
