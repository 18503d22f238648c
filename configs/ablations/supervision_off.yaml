# Ablation of the goal-relative supervision head (docs/model.md): the IL recipe of
# configs/il/film_64.yaml without it.
base: ../il/film_64.yaml
model:
  supervision: false
train:
  run_dir: runs/il_film_64_nosup
