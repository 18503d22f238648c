# rfsg_near05_again.yaml (400 more updates from rfsg_ppo_64_v3.pt, the rate decayed from 5e-5, seed 111) with the
# imitation term's steps within 1 m of the goal weighing 5 times more (il.near_goal_weight). There the expert
# (env.expert: shortest, expert_stop_heading 15) turns to the goal view and STOPs; v3 faces the view in 12-25% of
# its steps within 1 m, at chance (17%; docs/results.md, session 24). Those steps are a small share of each
# rollout, so an imitation term over all steps (ppo.il_coef 0.5) hardly reads them. The one change from its
# control: il.near_goal_weight. Beside rfsg_il2_again.yaml, which weighs the whole term 4 times more.
base: rfsg_near05_again.yaml
il:
  near_goal_weight: 5.0
  near_goal_distance: 1.0
train:
  run_dir: runs/ppo/rfsg_il_near_again
