# rfsg_kickstart_fusion.yaml from the agent fitted on its own frames (rfsg_fusion_rollouts.yaml), with the
# encoder and the goal-relative head frozen (train.frozen): the stop switch stays the fitted one, and the
# recurrent core and the actor learn the FiLM teacher's action distribution on the RFSG agent's own states
# (and PPO's moves), so that they adapt to what the fusions leave unfitted.
base: rfsg_kickstart_fusion.yaml
seed: 111
train:
  init_from: runs/pretrain_rfsg_fusion_rollouts/ckpt/ckpt.0001500.pt
  frozen: [encoder, supervision]
  total_frames: 102400
  checkpoint_interval: 50
  keep_checkpoints: 20
  run_dir: runs/ppo/rfsg_kickstart_frozen
