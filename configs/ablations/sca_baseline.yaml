# Tab. V (tab:EXP1_2, SCA), Baseline: FiLM without a feature-focus module.
base: ../film.yaml
