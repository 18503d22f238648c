# Session 10: the searching expert whose search ends on the goal's view, not its position
# (env.search_view_yaw=60), from the shipped film_grounded_64_v2.pt. rfsg diagnose on v2: where a turn at
# the start shows the goal's view (29 of 100 val easy + medium episodes) it finds it in 25; where it does
# not (71), it shares the view from afar in 16 and solves 19. The plain expert then walks the shortest
# path to a goal the frames do not show. Compare with film_continue_v2.yaml at the same frames and seed.
base: film_continue.yaml
seed: 102
env:
  expert: search
  search_view_yaw: 60.0
train:
  init_from: rfsg/data/checkpoints/film_grounded_64_v2.pt
  total_frames: 81920
  run_dir: runs/grounded/film_search_view
