# Cross-domain test (paper Tab. "trained on Gibson, validated on HM3D"): a Gibson-trained agent on the
# HM3D ImageNav episodes without fine-tuning, once per split val_easy, val_medium, val_hard
# (ImageNav-v1, one content/ file per scene; an episode's difficulty is its split's suffix).
# With a checkpoint, pass the env.habitat keys below as overrides (docs/habitat.md, section 5);
# this file serves the reference agents: rfsg eval --config configs/habitat/hm3d_eval.yaml --agent oracle
base: gibson_eval.yaml
env:
  split: val_easy
  habitat:
    dataset_type: ImageNav-v1
    data_path: data/datasets/imagenav/hm3d/v1/{split}/{split}.json.gz
eval:
  split: val_easy
