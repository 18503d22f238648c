# A second round of rfsg_fusion_rollouts.yaml (DAgger's next iteration): the fit goes on from the first
# round's fusions, on 40,000 frames of that agent's own training episodes.
base: rfsg_fusion_rollouts.yaml
train:
  init_from: runs/pretrain_rfsg_fusion_rollouts/ckpt/ckpt.0001500.pt
  run_dir: runs/pretrain_rfsg_fusion_rollouts2
pretrain:
  rollout_policy: runs/pretrain_rfsg_fusion_rollouts/ckpt/ckpt.0001500.pt
