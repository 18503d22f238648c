# rfsg_fusion_film.yaml with the imitation term labelled by the FiLM agent whose fused maps the fusions were
# fitted to (il.teacher, kickstarting; rfsg_kickstart_film.yaml did the same from the expert-trained RFSG PPO
# snapshot): KL(pi_FiLM || pi_RFSG) over every action, STOP included, on the RFSG agent's own states. The fitted
# agent starts near its teacher (val easy + medium 0.58 against 0.73) but makes twice its wrong STOPs, and the
# expert-labelled PPO fine-tune made more of them (docs/results.md, "RFSG's fusion taught by FiLM's").
base: rfsg_fusion_film.yaml
seed: 107
il:
  teacher: rfsg/data/checkpoints/film_ppo_64_v1.pt
ppo:
  il_coef: 1.0
train:
  init_from: runs/pretrain_rfsg_fusion_from_film_heads/ckpt/ckpt.0001500.pt
  run_dir: runs/ppo/rfsg_kickstart_fusion
