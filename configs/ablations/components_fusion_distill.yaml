# Tab. III (tab:EXP2, components), row 3: fusion + self-distillation.
base: ../film.yaml
model:
  fusion: rfsg
  distill: true
