# Tab. VI (tab:EXP1_3, WDM), WDM w/o A: W = x + b.
base: ../film.yaml
model:
  fusion: wdm_wo_a
