# rfsg_near05_again.yaml with 40% of the training episodes started inside the success distance at a random heading
# (env.near_start_fraction 0.4, against 0.15): the shipped agent's val easy episodes that run out of steps come
# within 0.5 m of the goal (median closest approach 0.29 m) and stay there for up to 90 steps at headings within
# 15 degrees of the goal view's, with P(STOP) at 0.1-0.3 (rfsg diagnose's search figures, session 22). The switch
# learns from the agent's own states, where such steps are rare; near starts make them common.
base: rfsg_near05_again.yaml
seed: 112
env:
  near_start_fraction: 0.4
train:
  run_dir: runs/ppo/rfsg_near05_again_starts04
