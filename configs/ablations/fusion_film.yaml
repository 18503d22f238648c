# Tab. IV (tab:EXP1_1, fusion architecture), FiLM: Y = f(g) * u + h(g).
base: ../film.yaml
