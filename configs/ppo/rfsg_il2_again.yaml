# rfsg_near05_again.yaml (400 more updates from rfsg_ppo_64_v3.pt, the rate decayed from 5e-5, seed 111) with the
# imitation term four times heavier (ppo.il_coef 2.0 instead of 0.5). The expert (env.expert: shortest,
# expert_stop_heading 15) turns to the goal view before it STOPs; v3 does not: within 1 m of the goal it faces the
# view in 12-25% of its steps, at chance (17%; docs/results.md, session 24), and its imitation loss stays at
# 0.92-0.96 through every PPO run. il_coef 0.25 was worse (session 18); above 0.5, toward the expert, it was never
# tried (the 1.0 runs were kickstarting from FiLM). The one change from its control: ppo.il_coef.
base: rfsg_near05_again.yaml
ppo:
  il_coef: 2.0
train:
  run_dir: runs/ppo/rfsg_il2_again
