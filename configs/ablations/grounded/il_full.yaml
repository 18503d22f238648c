# Component ablation, row 4, the full method: + the image scene graph on ground-truth detections with the
# place-trained node encoder, F_env rescaled to u_4 from the first frame (model.graph_scale: backbone, the
# default; the shipped RFSG ran its first 225,280 frames without it). The compression conv widens from the
# pretraining's 256 input channels: init_from zeroes F_env's 32. See pretrain_baseline.yaml.
base: il_fusion_distill.yaml
env:
  detections: true
model:
  scene_graph: true
  graph_nodes: 16
  node_encoder: rfsg/data/encoders/node_place_v1_64.pt
  graph_scale: backbone
train:
  run_dir: runs/ablation/il_full
