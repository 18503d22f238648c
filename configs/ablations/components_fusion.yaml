# Tab. III (tab:EXP2, components), row 2: SCA + WDM fusion only.
base: ../film.yaml
model:
  fusion: rfsg
