# Session 10: the control arm of film_search_view.yaml: film_grounded_64_v2.pt trained on by its own
# recipe (the shortest-path expert) for the same frames, with the same seed.
base: film_continue.yaml
seed: 102
train:
  init_from: rfsg/data/checkpoints/film_grounded_64_v2.pt
  total_frames: 81920
  run_dir: runs/grounded/film_continue_v2
