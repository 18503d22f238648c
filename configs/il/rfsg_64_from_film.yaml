# The full method (SCA + WDM fusion, self-distillation, the image scene graph) fine-tuned by DAgger
# from the shipped FiLM snapshot, as the official RFSG recipe fine-tunes from FGPrompt's weights
# (docs/training.md): both ResNet9 streams, the normaliser, the GRU, the actor and the goal-relative
# head load; the fusion blocks, the graph and the first compression conv start fresh. Same start,
# frames and beta as configs/il/film_64_continue.yaml. The frozen node encoder is the shipped
# snapshot's goal stream with its mean feature (rfsg encoder export; docs/model.md, "Node features").
base: film_64_continue.yaml
env:
  detections: true
model:
  fusion: rfsg
  distill: true
  distill_loss: cosine
  scene_graph: true
  graph_nodes: 16
  node_encoder: rfsg/data/encoders/node_encoder_v1_64.pt
train:
  run_dir: runs/il_rfsg_64
