# rfsg_lr_decay.yaml (rfsg_ppo_64_v2.pt's run) with the supervision loss's STOP term off (train.stop_coef 0): the
# switch's head gets no gradient under ppo.sample_moves (a STOP carries no policy gradient), so it stays where
# the 1,500-update checkpoint left it while the encoder under it moves. The end of the dose of
# rfsg_lr_decay_stop5.yaml / rfsg_lr_decay_stop02.yaml, whose wrong STOPs fell with the term's weight.
base: rfsg_lr_decay.yaml
train:
  stop_coef: 0.0
  run_dir: runs/ppo/rfsg_lr_decay_stop0
