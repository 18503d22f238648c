# The control of rfsg_fusion_downstream.yaml: the same 1,500 more steps from the same fit, the fusions alone.
base: rfsg_fusion_views_more.yaml
train:
  init_from: runs/pretrain_rfsg_fusion_views_more/ckpt/ckpt.0001500.pt
  run_dir: runs/pretrain_rfsg_fusion_views_more2
