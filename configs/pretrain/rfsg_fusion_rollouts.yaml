# rfsg_fusion_from_film_heads.yaml's fit carried on where the student walks: the pairs are the frames the
# fitted agent itself sees on 40,000 steps of its own training episodes (pretrain.rollout_policy: greedy STOP
# at 0.5, sampled moves; the training env's episodes of 1-5 m),
# each under its episode's goal, the teacher's fused maps the targets (rfsg.rl.rollout_pairs). The fit on the
# rendered views matched the teacher's STOP AUC on held-out views (0.948 against 0.952) and left the agent
# with twice the teacher's wrong STOPs on episodes (docs/results.md, "RFSG's fusion taught by FiLM's").
base: rfsg_fusion_from_film_heads.yaml
train:
  init_from: runs/pretrain_rfsg_fusion_from_film_heads/ckpt/ckpt.0001500.pt
  run_dir: runs/pretrain_rfsg_fusion_rollouts
pretrain:
  rollout_policy: runs/pretrain_rfsg_fusion_from_film_heads/ckpt/ckpt.0001500.pt
  rollout_frames: 40000
  visible_fraction: 0.0
  mask_direction: false
