# Tab. V (tab:EXP1_2, SCA), SCA w/ Parallel&add: S_W + C_W * X.
base: ../film.yaml
model:
  fusion: sca_parallel_add
