# Tab. IV (tab:EXP1_1, fusion architecture), FiLM w/o W1,W2: Y = u + g (no learnable fusion).
base: ../film.yaml
model:
  fusion: film_wo_w1_w2
