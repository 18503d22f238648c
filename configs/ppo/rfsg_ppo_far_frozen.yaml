# film_ppo_far_frozen.yaml for the shipped RFSG agent: rfsg_ppo_64_v1.pt's PPO recipe (rfsg_fusion_film.yaml) on
# 1-10 m goals with 300-step training episodes, the encoder (its fusions and scene graph with it) and the
# goal-relative head frozen (train.frozen), so the stop switch stays as shipped and PPO trains the recurrent
# core, the actor and the critic.
base: rfsg_fusion_film.yaml
seed: 110
env:
  max_goal_distance: 10.0
  max_steps: 300
train:
  # retired in session 19 (rfsg_ppo_64_v2.pt beats it): git show ca882db:rfsg/data/checkpoints/rfsg_ppo_64_v1.pt
  # > rfsg/data/checkpoints/rfsg_ppo_64_v1.pt restores it
  init_from: rfsg/data/checkpoints/rfsg_ppo_64_v1.pt
  frozen: [encoder, supervision]
  total_frames: 204800
  checkpoint_interval: 50
  keep_checkpoints: 20
  run_dir: runs/ppo/rfsg_ppo_far_frozen
