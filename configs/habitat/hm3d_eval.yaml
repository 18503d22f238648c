# Cross-domain test (paper Tab. "trained on Gibson, validated on HM3D"): a Gibson-trained agent on the
# HM3D ImageNav episodes without fine-tuning. Run once per difficulty:
#   rfsg eval --config configs/habitat/hm3d_eval.yaml --checkpoint C eval.split=val_easy
#   (then val_medium, val_hard). ImageNav-v1 episodes, one content/ file per scene; the difficulty of
#   each episode is its split's suffix.
base: gibson_eval.yaml
env:
  split: val_easy
  habitat:
    task_config: benchmark/nav/imagenav/imagenav_hm3d.yaml
    dataset_type: ImageNav-v1
    data_path: data/datasets/imagenav/hm3d/v1/{split}/{split}.json.gz
eval:
  split: val_easy
