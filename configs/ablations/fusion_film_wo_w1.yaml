# Tab. IV (tab:EXP1_1, fusion architecture), FiLM w/o W1: Y = u + h(g).
base: ../film.yaml
model:
  fusion: film_wo_w1
