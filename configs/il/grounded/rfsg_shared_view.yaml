# Issue 23 item 1, the RFSG agent by the grounded recipe, step 2: the DAgger of shared_view.yaml (the
# step that made film_grounded_64_v1.pt: visible STOP, the stop switch, the critic kept, beta 0.5,
# lr 3e-4) for the full method: SCA + WDM fusion, self-distillation and the image scene graph on
# ground-truth detections with the place-trained node encoder (rfsg encoder train,
# configs/encoder/node_place_v1_64.yaml; test ROC-AUC 0.992), started from the RFSG shared-view pretraining
# (configs/pretrain/rfsg_64_shared_view_snapshot.yaml). The first compression conv widens from FiLM's
# 256 input channels to 256 + F_env's 32: init_from loads the 256 and zeroes the 32. Same frames as
# film_grounded_64_v1.pt.
base: shared_view.yaml
env:
  detections: true
model:
  fusion: rfsg
  distill: true
  distill_loss: cosine
  scene_graph: true
  graph_nodes: 16
  node_encoder: rfsg/data/encoders/node_place_v1_64.pt
train:
  init_from: runs/pretrain_rfsg_64_sv_snapshot/ckpt/latest.pt
  total_frames: 368640
  checkpoint_interval: 40
  keep_checkpoints: 4
  run_dir: runs/grounded/rfsg_shared_view
