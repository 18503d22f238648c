# The control of rfsg_fusion_rollouts.yaml: the same 1,500 more steps from the same fit, on the rendered views
# instead of the student's own frames (everything else the same), so that what the rollouts add is told
# apart from what more fitting adds.
base: rfsg_fusion_rollouts.yaml
train:
  run_dir: runs/pretrain_rfsg_fusion_views_more
pretrain:
  rollout_policy: ""
