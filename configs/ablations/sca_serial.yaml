# Tab. V (tab:EXP1_2, SCA), SCA w/ serial: spatial attention of the channel-weighted goal feature.
base: ../film.yaml
model:
  fusion: sca_serial
