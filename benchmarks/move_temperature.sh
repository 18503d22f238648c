#!/bin/bash
# Issue 23, session 20: the moves' temperature (eval.move_temperature) for rfsg_ppo_64_v2's fp32 checkpoint on the
# 100 val easy + medium episodes, greedy STOP at 0.5, three seeds, paired against the same at 1 (the shipped
# setting). Needs benchmarks/rfsg_lr_decay.sh's runs (runs/ppo/rfsg_lr_decay). Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
C=runs/ppo/rfsg_lr_decay/ckpt/ckpt.0000400.pt
for t in 0.5 0.7 1.5; do
  val_moves $C rfsg_lr_decay_c400_T$t 101,1,2 easy,medium eval.move_temperature=$t
done
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --outcomes --a "moves at temperature 1 (shipped)=$S/rfsg_lr_decay_c400" \
  --b "1.5=$S/rfsg_lr_decay_c400_T1.5" --b "0.7=$S/rfsg_lr_decay_c400_T0.7" --b "0.5=$S/rfsg_lr_decay_c400_T0.5" --docs docs/results.md --snippet rfsg_v2_temperature
