# Tab. III (tab:EXP2, components), row 1: no fusion module, no distillation, no scene graph = FGPrompt.
base: ../film.yaml
