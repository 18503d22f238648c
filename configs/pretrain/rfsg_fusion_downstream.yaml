# rfsg_fusion_views_more.yaml's fit carried on for 1,500 more steps with the layers between the last fused
# map and the visual embedding (the compression conv and its linear layer) learning beside the fusions
# (pretrain.fusion_also), so that they can make up for what the fusions leave unfitted: the stage-4 map's R²
# stays at 0.83 while the embedding's is 0.96 (docs/results.md, "The fit carried on, on the student's own states").
base: rfsg_fusion_views_more.yaml
train:
  init_from: runs/pretrain_rfsg_fusion_views_more/ckpt/ckpt.0001500.pt
  run_dir: runs/pretrain_rfsg_fusion_downstream
pretrain:
  fusion_also: [encoder.compression, encoder.visual_fc]
