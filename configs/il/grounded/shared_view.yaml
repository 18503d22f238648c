# Issue 22, item 7, arm "+ shared-view pretraining": the searching-expert arm, started from the
# shared-view pretraining (rfsg pretrain --config configs/pretrain/film_64_shared_view.yaml) instead of
# the FiLM snapshot.
base: search.yaml
train:
  init_from: runs/pretrain_film_64_sv/ckpt/latest.pt
  run_dir: runs/grounded/shared_view
