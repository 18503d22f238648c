# Issue 22 item 4: pretraining on pairs that share a view. As film_64.yaml, plus: views of each goal's
# landmark from 2-4 m (STOP's hard negatives), 60% of the non-STOP pairs drawn with the goal position in
# view, direction targets only where it is in view, shifted and colour-jittered observations, and the
# view-match STOP label (env.stop_label_angle, 30 degrees by default), and the dense co-visibility
# target (which cells of the observation show an object that is in the goal image). The expert of the first-action
# labels turns to the goal heading before it STOPs, as in the grounded DAgger arms. The rendered views
# are kept in one cache for every shared-view run (the FiLM and RFSG fusions, from scratch or from the
# snapshot): the same env, views and seed render the same file.
base: film_64.yaml
env:
  expert_stop_heading: 15.0
train:
  run_dir: runs/pretrain_film_64_sv
pretrain:
  cache_dir: runs/pairs_v1_64_shared_view
  landmark_per_goal: 2
  visible_fraction: 0.6
  mask_direction: true
  augment_shift: 4
  augment_jitter: 0.2
  covis_coef: 1.0
