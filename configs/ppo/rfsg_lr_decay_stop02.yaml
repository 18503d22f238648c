# rfsg_lr_decay.yaml (rfsg_ppo_64_v2.pt's run) with the supervision loss's STOP term at a fifth of its weight
# (train.stop_coef 0.2): weighted 5 times (rfsg_lr_decay_stop5.yaml), and with the encoder held back
# (rfsg_lr_decay_encoder01.yaml), the switch fitted the training frames harder and STOPped wrongly on val more
# often (0.30 and 0.28 of the runs against 0.20); this is the other side of that dose.
base: rfsg_lr_decay.yaml
train:
  stop_coef: 0.2
  run_dir: runs/ppo/rfsg_lr_decay_stop02
