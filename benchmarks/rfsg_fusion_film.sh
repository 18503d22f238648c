#!/bin/bash
# Issue 23, the RFSG agent from the FiLM agent's fused maps (session 16): RFSG's SCA + WDM fusions fitted to
# film_ppo_64_v1.pt's FiLM with everything else loaded from it and frozen (configs/pretrain/rfsg_fusion_from_film.yaml,
# pretrain.trainable: fusion), the fit carried on with the goal-relative head among its targets
# (rfsg_fusion_from_film_heads.yaml), then the PPO fine-tune by the FiLM agent's own recipe with the scene graph
# and the self-distillation on (configs/ppo/rfsg_fusion_film.yaml). Each is measured on the 100 val easy + medium
# episodes with greedy STOP at 0.5 and sampled moves (rfsg eval; per-episode files in docs/data/stop_threshold/NAME/),
# paired against the shipped FiLM agent (benchmarks/paired_comparison.py). Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
FIT=runs/pretrain_rfsg_fusion_from_film/ckpt/ckpt.0003000.pt
HEADS=runs/pretrain_rfsg_fusion_from_film_heads/ckpt/ckpt.0001500.pt
[ -f $FIT ] || $RFSG pretrain --config configs/pretrain/rfsg_fusion_from_film.yaml
[ -f $HEADS ] || OMP_NUM_THREADS=1 $RFSG pretrain --config configs/pretrain/rfsg_fusion_from_film_heads.yaml
UPDATES=${UPDATES:-200,300,350,450,600,700}
train_to configs/ppo/rfsg_fusion_film.yaml runs/ppo/rfsg_fusion_film ${UPDATES##*,}
train_to configs/ppo/rfsg_kickstart_fusion.yaml runs/ppo/rfsg_kickstart_fusion 200
val_moves rfsg/data/checkpoints/film_ppo_64_v1.pt film_ppo_64_v1 101 easy,medium
val_moves $FIT rfsg_fusion_fit 101 easy,medium
val_moves $HEADS rfsg_fusion_fit_heads 101 easy,medium
B=()
for k in ${UPDATES//,/ }; do
  val_moves runs/ppo/rfsg_fusion_film/ckpt/ckpt.$(printf %07d $k).pt rfsg_fusion_ppo_c$k 101 easy,medium
  B+=(--b "+ PPO, $k updates=$S/rfsg_fusion_ppo_c$k")
done
for k in 100 200; do
  val_moves runs/ppo/rfsg_kickstart_fusion/ckpt/ckpt.$(printf %07d $k).pt rfsg_kick_fusion_c$k 101 easy,medium
  B+=(--b "fit + heads, kickstarted by FiLM, $k updates=$S/rfsg_kick_fusion_c$k")
done
$PY benchmarks/paired_comparison.py --seeds 101 --a "FiLM film_ppo_64_v1 (the teacher)=$S/film_ppo_64_v1" \
  --b "RFSG, fusions fitted (3,000 steps)=$S/rfsg_fusion_fit" --b "+ 1,500 steps with the head's outputs=$S/rfsg_fusion_fit_heads" \
  "${B[@]}" --docs docs/results.md --snippet rfsg_fusion_film
# The chosen checkpoint over three seeds, against the RFSG agent it replaces and the FiLM agent (its fp32 checkpoint)
val_moves runs/ppo/rfsg_fusion_film/ckpt/ckpt.0000350.pt rfsg_fusion_ppo_c350 1,2 easy,medium
val_moves runs/ppo/rfsg_fusion_film/ckpt/ckpt.0000200.pt rfsg_fusion_ppo_c200 1 easy,medium
val_moves runs/ppo/rfsg_fusion_film/ckpt/ckpt.0000600.pt rfsg_fusion_ppo_c600 1 easy,medium
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "RFSG PPO from rfsg_grounded_64_v1, 400 updates (wip)=$S/ppo_rfsg_v1_c400" \
  --b "RFSG from the fitted fusions + 350 PPO updates=$S/rfsg_fusion_ppo_c350" --b "FiLM film_ppo_64_v1 (fp32)=$S/ppo_film_v2_c2000" \
  --docs docs/results.md --snippet rfsg_fusion_seeds
for run in pretrain_rfsg_fusion_from_film pretrain_rfsg_fusion_from_film_heads; do
  [ -f docs/data/pretrain/$run/metrics.jsonl ] && continue  # the committed curve is the measured run's
  mkdir -p docs/data/pretrain/$run && cp runs/$run/metrics.jsonl runs/$run/config.yaml docs/data/pretrain/$run/
done
$PY benchmarks/pretrain_curve.py --fusion "FiLM film_ppo_64_v1 (the teacher)" --every 1000 \
  --run "RFSG fusions fitted=docs/data/pretrain/pretrain_rfsg_fusion_from_film" \
  --run "+ the head's outputs=docs/data/pretrain/pretrain_rfsg_fusion_from_film_heads" --docs docs/results.md --snippet rfsg_fusion_film
for run in rfsg_fusion_film rfsg_kickstart_fusion; do
  keep_curve runs/ppo/$run docs/data/ppo/$run
done
$PY benchmarks/train_curve.py --run "RFSG from the fitted fusions, expert-labelled=docs/data/ppo/rfsg_fusion_film" \
  --run "RFSG from the fit + heads, kickstarted by FiLM=docs/data/ppo/rfsg_kickstart_fusion" --block 50 \
  --docs docs/results.md --snippet rfsg_fusion_film
# The chosen RFSG checkpoint (the highest val SR over seeds, 350 updates) was shipped as rfsg_ppo_64_v1 (`ship
# runs/ppo/rfsg_fusion_film/ckpt/ckpt.0000350.pt rfsg_ppo_64_v1 "rfsg pretrain --config
# configs/pretrain/rfsg_fusion_from_film.yaml && rfsg train --config configs/ppo/rfsg_fusion_film.yaml
# train.total_frames=179200" 10 0.7`, then card_table) and measured once on test; retired in session 19 by
# rfsg_ppo_64_v2 (benchmarks/rfsg_lr_decay.sh), so the steps below read it from git.
N=rfsg_ppo_64_v1; C=$(retired $N ca882db)
split_table rfsg_ppo rfsg_grounded_64_v1=rfsg_grounded_64_v1 $N=$N film_ppo_64_v1=film_ppo_64_v1
# What the scene graph does in it: the same val episodes and seed with F_env zeroed, and F_env's share of the compression
graph_check $C $N $S/rfsg_fusion_ppo_c350 rfsg_ppo_graph
