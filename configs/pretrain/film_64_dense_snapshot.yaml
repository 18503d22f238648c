# Issue 22 item 4, the dense targets at scale: film_64_shared_view_snapshot.yaml (the pretraining that made
# film_grounded_64_v1.pt: same start, pairs, steps and lr) plus the three training-only dense heads, the
# co-visibility map, the in-view bit and the coarse depth map, so that the two runs differ by those targets
# only. The question: do they teach "which way" (held-out direction accuracy 0.50 without them, target
# 0.8)? The pairs carry the depth field, so the cache renders once more (same views, same seed).
base: film_64_shared_view_snapshot.yaml
train:
  num_threads: 1
  run_dir: runs/pretrain_film_64_dense_snapshot
pretrain:
  covis_coef: 1.0
  inview_coef: 1.0
  depth_coef: 1.0
