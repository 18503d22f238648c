# rfsg_near05_again.yaml (400 more updates from rfsg_ppo_64_v3.pt, the rate decayed from 5e-5, seed 111) with
# FGPrompt's reward, DistanceToView (env.reward: distance_to_view; official code R:src/environment.py): inside
# the success radius the progress term is the decrease of d + theta, so turning toward the goal view's heading
# pays as walking toward it does, and the success bonus is halved unless the heading is within 25 degrees.
# v3's runs that run out of steps on val easy stand within 1 m for a median of 113 steps (docs/results.md, session
# 22), and its switch fires at the goal view; habitat's reward (progress in d only) pays nothing for facing it.
# The one change from its control, rfsg_near05_again.yaml: the reward.
base: rfsg_near05_again.yaml
env:
  reward: distance_to_view
train:
  run_dir: runs/ppo/rfsg_dtv_again
