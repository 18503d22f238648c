# Tab. V (tab:EXP1_2, SCA), SCA w/o spatial: C_W * X only.
base: ../film.yaml
model:
  fusion: sca_wo_spatial
