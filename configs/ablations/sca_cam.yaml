# Tab. V (tab:EXP1_2, SCA), CAM (CBAM channel attention) on the goal feature before FiLM's W1.
base: ../film.yaml
model:
  fusion: cam
