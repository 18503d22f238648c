# rfsg_near05_again.yaml with the training episodes as long as the evaluation's, 500 steps against 150, on the same
# 1-5 m goals: a fifth of rfsg_ppo_64_v3's val easy successes take more than 150 steps, and its val easy episodes
# that run out of steps stand at the goal view and hover there from step 200-360 on (rfsg diagnose's search
# figures, session 22), states that 150-step training episodes never reach. rfsg_near05_again.yaml is the control.
base: rfsg_near05_again.yaml
seed: 113
env:
  max_steps: 500
train:
  run_dir: runs/ppo/rfsg_near05_again_steps500
