# Tab. V (tab:EXP1_2, SCA), SCA (ours): C_W * S_W (Eq. 4) before FiLM's W1.
base: ../film.yaml
model:
  fusion: sca
