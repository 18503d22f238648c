# Issue 22, item 7: the "+ stop switch" arm with the snapshot's critic kept (train.init_reset_critic=false)
# instead of re-initialised. Every arm before re-initialised it, and every arm lost SR against the
# snapshot: this arm tests whether the reset critic's value gradients (grad norm ~4.3 against a clip of
# 1.0, through the shared encoder and GRU) are what degrades the continuation.
base: stop_switch.yaml
train:
  init_reset_critic: false
  run_dir: runs/grounded/stop_switch_critic
