# Official-code parity on top of gibson.yaml (reference §4): habitat's four actions (no BACKWARD; needed
# to fine-tune from FGPrompt's mid-fusion-r9 checkpoint, see `rfsg convert-checkpoint`) and habitat's
# goal heading seeded by Python's salted hash of the episode id (fix PYTHONHASHSEED to repeat a run).
base: gibson.yaml
env:
  num_actions: 4
  habitat:
    goal_yaw: python_hash
