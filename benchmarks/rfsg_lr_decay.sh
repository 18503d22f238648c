#!/bin/bash
# Issue 23, session 19: the RFSG PPO run's best val checkpoint (1,500 updates, committed as
# wip/rfsg_fusion_ppo_wip.pt) carried on for 400 updates with the learning rate decayed linearly to 0
# (configs/ppo/rfsg_lr_decay.yaml), where the constant-rate run's single checkpoints oscillated on val.
# Each checkpoint is measured on the 100 val easy + medium episodes with greedy STOP at 0.5 and sampled moves
# over three seeds, paired (benchmarks/paired_comparison.py) against the checkpoint it goes on from.
# Needs benchmarks/ppo_longer.sh's val runs of the 1,500-update checkpoint. Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
UPDATES=${UPDATES:-200,400}
train_to configs/ppo/rfsg_lr_decay.yaml runs/ppo/rfsg_lr_decay ${UPDATES##*,}
B=()
for k in ${UPDATES//,/ }; do
  val_moves runs/ppo/rfsg_lr_decay/ckpt/ckpt.$(printf %07d $k).pt rfsg_lr_decay_c$k 101,1,2 easy,medium
  B+=(--b "+ $k updates, learning rate decayed to 0 over 400=$S/rfsg_lr_decay_c$k")
done
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "1,500 updates at the constant rate (the start)=$S/rfsg_fusion_ppo_c1500" \
  "${B[@]}" --b "FiLM film_ppo_64_v1 (2,000 updates, fp32)=$S/ppo_film_v2_c2000" --docs docs/results.md --snippet rfsg_lr_decay
[ -f docs/data/ppo/rfsg_lr_decay/metrics.jsonl ] || { mkdir -p docs/data/ppo/rfsg_lr_decay &&
  cp runs/ppo/rfsg_lr_decay/metrics.jsonl docs/data/ppo/rfsg_lr_decay/; }
$PY benchmarks/train_curve.py --run "RFSG from 1,500 updates, learning rate decayed to 0=docs/data/ppo/rfsg_lr_decay" --block 100 \
  --docs docs/results.md --snippet rfsg_lr_decay_curve
