# Issue 22 item 4 on top of the shipped FiLM snapshot: the shared-view pretraining (landmark hard
# negatives, 60% of the non-STOP pairs with the goal position in view, direction targets masked to
# them, augmented observations, the view-match STOP label) started from film_pt_il_64_v1.pt instead of
# random weights, at a fine-tuning learning rate, without the co-visibility target (the run of session 7
# predates it). Then: configs/il/grounded/shared_view.yaml.
base: film_64_shared_view.yaml
train:
  init_from: rfsg/data/checkpoints/film_pt_il_64_v1.pt
  init_keep_actions: true
  init_reset_critic: false
  run_dir: runs/pretrain_film_64_sv_snapshot
pretrain:
  lr: 3.0e-4
  steps: 4000
  covis_coef: 0.0
