# Tab. IV (tab:EXP1_1, fusion architecture), FiLM w/o W2: Y = f(g) * u + g.
base: ../film.yaml
model:
  fusion: film_wo_w2
