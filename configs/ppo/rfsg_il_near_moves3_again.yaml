# The dose beside rfsg_il_near_moves_again.yaml (coef 1.0), started with it: coef 3.0. As there,
# rfsg_near05_again.yaml (400 more updates from rfsg_ppo_64_v3.pt, the rate decayed from 5e-5, seed 111) with a
# moves-only imitation term on the steps within 1 m of the goal where the expert moves (il.near_goal_moves_coef
# 3.0: the cross-entropy of the moves given no STOP, which sends no gradient to the STOP switch). There the expert
# (env.expert: shortest, expert_stop_heading 15) turns to the goal view; v3 faces it in 12-25% of its steps within
# 1 m, at chance (17%). rfsg_il_near_again.yaml weighed those steps 5 times in the whole term, STOP included: on val
# easy SR rose 0.848 -> 0.884 and on medium fell 0.700 -> 0.648, with more runs that never STOP (0.220 -> 0.268;
# docs/results.md, session 25): there the expert's turns also pushed the switch down at frames its own label calls
# positive (within 0.5 m and 30 degrees; the expert STOPs within 15). This keeps the switch out of it. The one
# change from its control: il.near_goal_moves_coef.
base: rfsg_near05_again.yaml
il:
  near_goal_moves_coef: 3.0
  near_goal_distance: 1.0
train:
  run_dir: runs/ppo/rfsg_il_near_moves3_again
