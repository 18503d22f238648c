# The FiLM counterpart of rfsg_lr_decay_near05.yaml (rfsg_ppo_64_v3.pt's last step): the shipped FiLM agent
# carried on 400 updates with the rate decayed to 0 (film_ppo_lr_decay.yaml) and the STOP switch's label
# positive only within 0.5 m (env.stop_label_distance; success stays at 1 m), so that the two agents differ
# only in what the paper changes. FiLM's wrong STOPs sit just outside the radius too (median 1.23 m on val).
base: film_ppo_lr_decay.yaml
env:
  stop_label_distance: 0.5
train:
  run_dir: runs/ppo/film_lr_decay_near05
