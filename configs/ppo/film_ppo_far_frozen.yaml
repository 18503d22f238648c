# film_ppo_far.yaml with the stop switch kept as shipped: the encoder and the goal-relative head (whose STOP
# logit on the visual embedding is the switch) frozen (train.frozen), so PPO on the far goals trains the
# recurrent core, the actor and the critic only. On the far goals without it, the switch's supervision loss
# rose from 0.02 to 0.09 and wrong STOPs from 19 to 52 on val (docs/results.md, "On to the far goals").
base: film_ppo_far.yaml
seed: 107
train:
  frozen: [encoder, supervision]
  total_frames: 102400
  checkpoint_interval: 50
  keep_checkpoints: 20
  run_dir: runs/ppo/film_ppo_far_frozen
