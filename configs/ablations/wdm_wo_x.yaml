# Tab. VI (tab:EXP1_3, WDM), WDM w/o x: W = A + b.
base: ../film.yaml
model:
  fusion: wdm_wo_x
