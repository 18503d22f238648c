# rfsg_ppo_64_v3.pt's own last step (rfsg_lr_decay_near05.yaml: 400 updates from wip/rfsg_fusion_ppo_wip.pt, the
# rate decayed from 1e-4, the STOP label within 0.5 m, seed 110) with FGPrompt's reward, DistanceToView
# (env.reward: distance_to_view), as rfsg_dtv_again.yaml explains. The one change from v3's run: the reward.
base: rfsg_lr_decay_near05.yaml
env:
  reward: distance_to_view
train:
  run_dir: runs/ppo/rfsg_lr_decay_near05_dtv
