# FGPrompt mid-fusion baseline (the "Baseline" / "FiLM" row of every table): FiLM after each ResNet9
# stage, no self-distillation, no scene graph. 2,979,877 trainable parameters at 128 x 128 with
# env.num_actions=4 (docs/model.md).
model:
  fusion: film
  distill: false
  scene_graph: false
