# rfsg_fusion_film.yaml's PPO fine-tune (the FiLM agent's recipe, scene graph and self-distillation on) from
# the fusions fitted on the student's own states (configs/pretrain/rfsg_fusion_rollouts.yaml) instead of
# on the rendered views alone.
base: rfsg_fusion_film.yaml
seed: 109
train:
  init_from: runs/pretrain_rfsg_fusion_rollouts/ckpt/latest.pt
  total_frames: 179200
  run_dir: runs/ppo/rfsg_fusion_rollouts
