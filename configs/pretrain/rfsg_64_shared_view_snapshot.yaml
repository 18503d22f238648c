# Issue 23 item 1, the RFSG agent by the grounded recipe, step 1: the shared-view pretraining of
# film_64_shared_view_snapshot.yaml (the step that made film_grounded_64_v1.pt) with RFSG's fusion
# (SCA + WDM) and self-distillation, from the same FiLM snapshot: the ResNet9 streams, the GRU, the
# heads and the supervision head load, the fusion blocks start fresh. Same pairs, steps and lr as the
# FiLM run, so that the two agents have the same pretraining budget. Then
# configs/il/grounded/rfsg_shared_view.yaml.
base: film_64_shared_view_snapshot.yaml
model:
  fusion: rfsg
  distill: true
  distill_loss: cosine
train:
  num_threads: 1
  run_dir: runs/pretrain_rfsg_64_sv_snapshot
