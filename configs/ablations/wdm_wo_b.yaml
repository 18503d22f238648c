# Tab. VI (tab:EXP1_3, WDM), WDM w/o b: W = A * x.
base: ../film.yaml
model:
  fusion: wdm_wo_b
