# Tab. VI (tab:EXP1_3, WDM), WDM (ours): W = A * x + b (Eq. 7) in place of FiLM's convolutions.
base: ../film.yaml
model:
  fusion: wdm
