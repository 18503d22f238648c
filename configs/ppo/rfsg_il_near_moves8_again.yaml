# The next dose after rfsg_il_near_moves3_again.yaml (il.near_goal_moves_coef 3.0), whose val SPL rose beyond noise
# against v3 (0.581 against 0.527; +0.035 [+0.002, +0.069] against its control) at the same SR, while 1.0 moved
# nothing (docs/results.md, session 25): 8.0. Otherwise the same, 400 more updates from rfsg_ppo_64_v3.pt
# (rfsg_near05_again.yaml: the rate decayed from 5e-5, seed 111).
base: rfsg_il_near_moves_again.yaml
il:
  near_goal_moves_coef: 8.0
train:
  run_dir: runs/ppo/rfsg_il_near_moves8_again
