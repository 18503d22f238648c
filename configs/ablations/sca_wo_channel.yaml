# Tab. V (tab:EXP1_2, SCA), SCA w/o channel: S_W only.
base: ../film.yaml
model:
  fusion: sca_wo_channel
