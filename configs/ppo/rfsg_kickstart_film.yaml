# Kickstarting (Schmitt et al. 2018): the RFSG agent's PPO fine-tune (rfsg_v1_moves_il.yaml) with the imitation
# term labelled by the shipped FiLM agent film_ppo_64_v1.pt instead of the shortest-path expert (il.teacher,
# rfsg.rl.teacher): KL(pi_FiLM || pi_RFSG) on the RFSG agent's own states, whose labels, unlike the expert's
# turns towards unseen goals, can be inferred from the frames. From the committed 400-update RFSG PPO snapshot.
base: rfsg_v1_moves_il.yaml
seed: 105
il:
  teacher: rfsg/data/checkpoints/film_ppo_64_v1.pt
ppo:
  il_coef: 1.0
train:
  init_from: rfsg/data/checkpoints/wip/rfsg_ppo_64_wip.pt
  total_frames: 1024000
  run_dir: runs/ppo/rfsg_kickstart_film
