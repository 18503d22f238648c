# Session 10: the STOP switch of film_grounded_64_v2.pt recalibrated to a tighter label, its policy unchanged.
# On the 100 val easy + medium episodes, 10 of v2's 27 wrong STOPs are at 1.04-1.28 m: the switch's label
# is positive out to the 1 m success radius (the expert STOPs inside 0.5 m), and its errors land on the
# radius. Here only the supervision head (whose STOP logit is the switch) trains, on the shared-view
# pairs, with the bit positive within 0.5 m and 30 degrees (env.stop_label_distance); the encoder, GRU,
# actor and critic stay as shipped.
base: film_64_shared_view_snapshot.yaml
env:
  stop_label_distance: 0.5
model:
  stop_switch: true
train:
  init_from: rfsg/data/checkpoints/film_grounded_64_v2.pt
  num_threads: 1
  run_dir: runs/pretrain_film_v2_switch_05
pretrain:
  trainable: supervision
  steps: 1000
  lr: 1.0e-3
