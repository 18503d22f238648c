# Tab. III (tab:EXP2, components), row 4: fusion + self-distillation + scene graph (the full method).
base: ../rfsg.yaml
