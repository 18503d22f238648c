# The shipped grounded FiLM agent (film_grounded_64_v1.pt) trained on by the recipe that made it
# (shared_view.yaml: visible STOP, the stop switch, the critic kept, beta 0.5, lr 3e-4), with a new
# seed so that it draws episodes its first 368,640 frames did not see.
base: shared_view.yaml
seed: 101
train:
  # retired in session 17 (film_ppo_64_v1.pt beats it): git show c099862:rfsg/data/checkpoints/film_grounded_64_v1.pt
  # > rfsg/data/checkpoints/film_grounded_64_v1.pt restores it
  init_from: rfsg/data/checkpoints/film_grounded_64_v1.pt
  total_frames: 737280
  checkpoint_interval: 40
  keep_checkpoints: 4
  run_dir: runs/grounded/film_continue
