# RFSG's fusions (SCA + WDM) taught to compute what film_ppo_64_v1.pt's FiLM computes (pretrain.trainable:
# fusion, rfsg.rl.fusion_fit): every other tensor -- both ResNet9 streams, the compression, the GRU, the actor,
# the critic and the STOP switch -- is the FiLM agent's, loaded and frozen, and after each stage the RFSG
# fusion's map is regressed on FiLM's on the shared-view pairs (plus the visual embedding), and so is its goal
# contrast. The result is an RFSG agent without the scene graph that navigates, below its teacher (val easy +
# medium 0.55 against 0.73, docs/results.md); rfsg train --init-from then adds the graph (its compression
# channels start at zero) and the self-distillation.
base: film_64_shared_view_snapshot.yaml
model:
  fusion: rfsg
  distill: true
  stop_switch: true
train:
  init_from: rfsg/data/checkpoints/film_ppo_64_v1.pt
  init_keep_actions: true
  init_reset_critic: false
  num_threads: 2
  run_dir: runs/pretrain_rfsg_fusion_from_film
pretrain:
  trainable: fusion
  action_coef: 0.0
  steps: 3000
  lr: 1.0e-3
  eval_interval: 250
  checkpoint_interval: 250
