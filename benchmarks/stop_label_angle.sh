#!/bin/bash
# Issue 22 item 1: the view-match STOP label at 30 degrees against NRNS's 60, on the shipped FiLM agent. Its STOP
# switch is recalibrated alone on the shared-view pairs with each label (configs/pretrain/film_ppo_switch_{30,60}.yaml),
# and each is measured on the 100 val easy + medium episodes with greedy STOP at 0.5 and sampled moves, seed 101,
# paired against the 30 degree run, the control for the procedure (docs/results.md, "The STOP label's angle").
# Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
for a in 30 60; do
  c=runs/pretrain_film_ppo_switch_$a/ckpt/ckpt.0001000.pt
  [ -f $S/film_ppo_switch_$a/t0.5_moves_s101_medium/episodes.csv ] || [ -f $c ] || \
    OMP_NUM_THREADS=1 $RFSG pretrain --config configs/pretrain/film_ppo_switch_$a.yaml
  val_moves $c film_ppo_switch_$a 101 easy,medium
done
val_moves rfsg/data/checkpoints/film_ppo_64_v1.pt film_ppo_64_v1 101 easy,medium
$PY benchmarks/paired_comparison.py --seeds 101 --a "label 30°, recalibrated=$S/film_ppo_switch_30" \
  --b "label 60°, recalibrated=$S/film_ppo_switch_60" --b "the shipped switch=$S/film_ppo_64_v1" \
  --docs docs/results.md --snippet stop_label_angle
