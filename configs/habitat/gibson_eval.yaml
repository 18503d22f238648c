# Gibson ImageNav evaluation: the Mezghani test split (14 unseen scenes, stored as val/), 500 steps
# per episode, every episode once. Same agent and simulator settings as gibson.yaml. With a
# checkpoint its own env settings apply (docs/habitat.md, section 5); this file serves --agent oracle/random.
base: gibson.yaml
env:
  split: test
  max_steps: 500
eval:
  split: test        # rfsg eval runs the envs with eval.split and eval.max_steps
  max_steps: 500
  num_envs: 10       # at most the 14 test scenes
