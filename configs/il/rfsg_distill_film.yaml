# Policy distillation on the student's own states (DAgger with beta = 0 and a teacher, Ross et al. 2011;
# Rusu et al. 2016): the RFSG agent (the committed 400-update PPO snapshot) imitates the shipped FiLM agent
# film_ppo_64_v1.pt, KL(pi_FiLM || pi_RFSG) over the whole action distribution (il.teacher, rfsg.rl.teacher),
# rolling out as it is evaluated (greedy STOP at 0.5, sampled moves). kickstart's PPO arm
# (configs/ppo/rfsg_kickstart_film.yaml, lr 1e-4, 4 minibatches per 512 frames) left the KL at 0.08-0.10 over
# 180 updates; this arm takes 3x the learning rate and 2 more minibatches per update from the last 64 episodes.
base: ../ppo/rfsg_kickstart_film.yaml
ppo:
  il_coef: 0.0
  lr: 3.0e-4
  critic_warmup_updates: 0
il:
  beta_start: 0.0
  beta_end: 0.0
  beta_frames: 0
  buffer_episodes: 64
  buffer_passes: 2
train:
  algo: il
  run_dir: runs/il/rfsg_distill_film
