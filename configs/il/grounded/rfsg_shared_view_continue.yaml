# The RFSG grounded-recipe run (rfsg_shared_view.yaml) carried on from its committed snapshot
# (rfsg/data/checkpoints/wip/rfsg_grounded_64_wip.pt, 225,280 of its 368,640 frames, session 8) on a
# machine without that run's runs/ folder: the weights, the actor and the critic load; the optimiser
# state does not. With a new seed, so that its episodes are new; the frames left of the budget.
# Its first 225,280 frames ran with F_env unscaled (the snapshot reads as model.graph_scale=none): F_env
# was 0.001 of u_4 by RMS and zeroing the graph changed no episode. These frames rescale F_env to u_4's
# RMS (docs/model.md), so the F_env weights of the compression conv, at 0.0018 RMS, begin to matter.
base: rfsg_shared_view.yaml
seed: 101
model:
  graph_scale: backbone
train:
  init_from: rfsg/data/checkpoints/wip/rfsg_grounded_64_wip.pt
  total_frames: 143360
  run_dir: runs/grounded/rfsg_shared_view_continue
