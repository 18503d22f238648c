# Issue 22 item 4, 64 px against 128 px: film_64_shared_view.yaml (FiLM from random weights, shared-view pairs,
# the co-visibility target) at 128 px, where the last ResNet9 stage is 4 x 4 instead of 2 x 2. Run side by side
# with the 64 px config, one thread each, and compared at equal learner wall clock (docs/results.md).
base: film_64_shared_view.yaml
env:
  resolution: 128
train:
  run_dir: runs/pretrain_film_128_sv
pretrain:
  cache_dir: runs/pairs_v1_128_shared_view
