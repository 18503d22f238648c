# Tab. VI (tab:EXP1_3, WDM), Baseline: FiLM's 1x1 convolutions generate the weights.
base: ../film.yaml
