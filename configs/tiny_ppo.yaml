# PPO on the task and frame budget of configs/tiny_il.yaml (the baseline of the IL learning test),
# with the PPO settings of configs/tiny.yaml.
base: tiny_il.yaml
model:
  supervision: false
ppo:
  normalize_advantage: true
  bootstrap_truncation: false
  max_grad_norm: 0.2
train:
  algo: ppo
