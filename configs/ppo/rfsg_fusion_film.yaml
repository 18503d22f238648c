# The RFSG agent's PPO fine-tune (rfsg_v1_moves_il.yaml's recipe, which is film_ppo_64_v1.pt's) started from
# RFSG fusions taught by FiLM's (configs/pretrain/rfsg_fusion_from_film.yaml): every other tensor is
# film_ppo_64_v1.pt's, so the run starts from an RFSG agent that already navigates (0.55 on val easy + medium,
# its teacher 0.73), and the scene graph (its compression channels at zero, F_env at u_4's scale) and the self-distillation join here.
base: rfsg_v1_moves_il.yaml
seed: 106
train:
  init_from: runs/pretrain_rfsg_fusion_from_film/ckpt/latest.pt
  init_keep_actions: true
  init_reset_critic: false
  total_frames: 256000
  checkpoint_interval: 50
  keep_checkpoints: 20
  run_dir: runs/ppo/rfsg_fusion_film
