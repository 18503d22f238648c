# rfsg_lr_decay.yaml (rfsg_ppo_64_v2.pt's run) with the supervision loss's STOP term weighted 5 times
# (train.stop_coef): PPO costs the RFSG switch discrimination ("The STOP switch on the same frames") and
# rfsg_ppo_64_v2 stops wrongly in 24 of 100 val easy + medium episodes against FiLM's 11, while the term that
# trains the switch is a mean over every step and weighs 0.05 beside the other supervision parts' 0.3-0.7.
# Same start, seed and rollouts' first update; only the loss differs.
base: rfsg_lr_decay.yaml
train:
  stop_coef: 5.0
  run_dir: runs/ppo/rfsg_lr_decay_stop5
