# Issue 22, item 7, arm "+ shared-view pretraining": the stop-switch arm with the critic kept
# (stop_switch_critic.yaml), started from the shared-view pretraining of the snapshot
# (rfsg pretrain --config configs/pretrain/film_64_shared_view_snapshot.yaml) instead of the snapshot
# itself, so that the two arms differ by the pretraining only.
base: stop_switch_critic.yaml
train:
  init_from: runs/pretrain_film_64_sv_snapshot/ckpt/latest.pt
  run_dir: runs/grounded/shared_view
