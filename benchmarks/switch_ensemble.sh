#!/bin/bash
# Issue 23, session 24: a second agent's STOP switch read beside rfsg_ppo_64_v3's on v3's own val walks
# (benchmarks/switch_ensemble.py): FiLM's PPO agent, whose weights v3 was made from, and FiLM's DAgger agent before
# PPO (whose switch PPO had not yet cost discrimination, docs/results.md session 18). Each recording (val easy,
# val medium, 100 training-split walks) takes 10-18 min at one thread and is cached in runs/switch_ensemble/.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
export OMP_NUM_THREADS=1
for second in film_ppo_64_v1 film_grounded_64_v2; do
  $PY benchmarks/switch_ensemble.py --agent rfsg/data/checkpoints/rfsg_ppo_64_v3.pt \
    --second rfsg/data/checkpoints/$second.pt --docs docs/results.md --snippet rfsg_v3_$second
done
