# Issue 22 item 1, the view-match STOP label at 30 degrees (this project's) against NRNS's 60: the STOP switch
# of film_ppo_64_v1.pt recalibrated on the shared-view pairs with the bit positive within 1 m and 30 degrees of
# the goal view's heading, its policy unchanged (pretrain.trainable: supervision, as film_v2_switch_05.yaml).
# The 30 and 60 degree runs differ in the label alone, so the 30 degree run is the control for the procedure.
base: film_v2_switch_05.yaml
env:
  stop_label_distance: 0.0
  stop_label_angle: 30.0
train:
  init_from: rfsg/data/checkpoints/film_ppo_64_v1.pt
  run_dir: runs/pretrain_film_ppo_switch_30
