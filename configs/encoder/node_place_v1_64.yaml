# Issue 23 item 2: the scene graph's node encoder trained to tell places apart (rfsg encoder train):
# InfoNCE on the cosine of F_Image over anchor/partner views of 400 train scenes of benchmark v1 at
# 64 px, the other rooms of the same apartments as negatives; held-out ROC-AUC on val pairs.
# 600 steps (val ROC-AUC 0.991 from 0.919; test 0.992, docs/detection.md).
# rfsg encoder train --config configs/encoder/node_place_v1_64.yaml --out rfsg/data/encoders/node_place_v1_64.pt
env:
  version: v1
  resolution: 64
detector:
  encoder:
    scenes: 400
    pairs_per_scene: 32
    steps: 600
    batch_scenes: 8
    pairs_per_batch_scene: 16
    threads: 1
    cache_dir: runs/encoder_views
