#!/bin/bash
# Issue 23, session 18: the two PPO fine-tunes carried on.
# - RFSG: the first RFSG PPO run (configs/ppo/rfsg_fusion_film.yaml, whose 350-update checkpoint is the shipped
#   rfsg_ppo_64_v1) carried on to 2,000 updates, the FiLM agent's budget (1,024,000 frames).
# - FiLM: the shipped film_ppo_64_v1 carried on for 400 updates with the imitation term halved
#   (configs/ppo/film_ppo_il025.yaml), and with the learning rate decayed to 0 (film_ppo_lr_decay.yaml).
# Each checkpoint is measured on the 100 val easy + medium episodes with greedy STOP at 0.5 and sampled moves,
# paired (benchmarks/paired_comparison.py) against the checkpoint it goes on from. Needs the runs of
# benchmarks/rfsg_fusion_film.sh and benchmarks/rfsg_fusion_rollouts.sh. Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
train_to configs/ppo/film_ppo_il025.yaml runs/ppo/film_ppo_il025 400
val_moves runs/ppo/film_ppo_il025/ckpt/ckpt.0000400.pt film_il025_c400 101,1,2 easy,medium
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "film_ppo_64_v1 (2,000 updates at 0.5, the start)=$S/ppo_film_v2_c2000" \
  --b "+ 400 updates at 0.25=$S/film_il025_c400" \
  --b "+ 400 updates at 0.5 (the first run carried on)=$S/ppo_film_v2_c2400" --docs docs/results.md --snippet film_il025
train_to configs/ppo/film_ppo_lr_decay.yaml runs/ppo/film_ppo_lr_decay 400
val_moves runs/ppo/film_ppo_lr_decay/ckpt/ckpt.0000400.pt film_lr_decay_c400 101,1,2 easy,medium
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "film_ppo_64_v1 (2,000 updates, the start)=$S/ppo_film_v2_c2000" \
  --b "+ 400 updates, learning rate decayed to 0=$S/film_lr_decay_c400" \
  --b "+ 400 updates at the constant rate (the first run carried on)=$S/ppo_film_v2_c2400" --docs docs/results.md --snippet film_lr_decay
for k in 1500 2000; do
  train_to configs/ppo/rfsg_fusion_film.yaml runs/ppo/rfsg_fusion_film $k
  val_moves runs/ppo/rfsg_fusion_film/ckpt/ckpt.$(printf %07d $k).pt rfsg_fusion_ppo_c$k 101,1,2 easy,medium
done
keep_curve runs/ppo/rfsg_fusion_film docs/data/ppo/rfsg_fusion_film_2000
$PY benchmarks/train_curve.py --run "RFSG from the fitted fusions, to 2,000 updates=docs/data/ppo/rfsg_fusion_film_2000" --block 250 \
  --docs docs/results.md --snippet rfsg_ppo_2000
B=(); for k in 600 1500 2000; do B+=(--b "$k updates=$S/rfsg_fusion_ppo_c$k"); done
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "350 updates (shipped rfsg_ppo_64_v1)=$S/rfsg_fusion_ppo_c350" "${B[@]}" \
  --docs docs/results.md --snippet rfsg_ppo_2000
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "1,500 updates=$S/rfsg_fusion_ppo_c1500" \
  --b "2,000 updates=$S/rfsg_fusion_ppo_c2000" --b "FiLM film_ppo_64_v1 (2,000 updates, fp32)=$S/ppo_film_v2_c2000" \
  --docs docs/results.md --snippet rfsg_ppo_1500
# The highest val SR over three seeds when it was measured (1,500 updates; within noise of 350), fp16 as a shipped
# file would be, on val, test and test_unseen once, beside the shipped rfsg_ppo_64_v1 and FiLM
N=rfsg_fusion_ppo_c1500; C=runs/ship/$N.pt; E=docs/data/eval
[ -f $C ] || $RFSG snapshot runs/ppo/rfsg_fusion_film/ckpt/ckpt.0001500.pt --out $C --set model.stop_threshold=0.5
for s in val test test_unseen; do
  [ -f $E/${N}_moves.$s.json ] || OMP_NUM_THREADS=1 $RFSG eval --checkpoint $C --split $s --num-envs 1 --sample-moves \
    --out runs/ship/$N/$s --json $E/${N}_moves.$s.json
done
split_table rfsg_ppo_c1500 "rfsg_ppo_64_v1 (350 updates)=rfsg_ppo_64_v1" "1,500 updates=$N" film_ppo_64_v1=film_ppo_64_v1
# The 1,500-update checkpoint (the best on val), weights only, as the committed continuation point
$RFSG snapshot runs/ppo/rfsg_fusion_film/ckpt/ckpt.0001500.pt --out rfsg/data/checkpoints/wip/rfsg_fusion_ppo_wip.pt --set model.stop_threshold=0.5
