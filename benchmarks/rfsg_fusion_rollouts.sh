#!/bin/bash
# Issue 23, session 17: the RFSG fusion fit (benchmarks/rfsg_fusion_film.sh) carried on, on the student's own
# training-episode frames (configs/pretrain/rfsg_fusion_rollouts.yaml, pretrain.rollout_policy) against the
# same steps on the rendered views (rfsg_fusion_views_more.yaml, the control), a second round of the former
# (rfsg_fusion_rollouts2.yaml), the PPO fine-tune from the first round (configs/ppo/rfsg_fusion_rollouts.yaml),
# and the first PPO run carried on past 700 updates. Each is measured on the 100 val easy + medium episodes
# with greedy STOP at 0.5 and sampled moves, paired (benchmarks/paired_comparison.py). Needs the runs of
# benchmarks/rfsg_fusion_film.sh. Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
HEADS=runs/pretrain_rfsg_fusion_from_film_heads/ckpt/ckpt.0001500.pt
for c in rfsg_fusion_rollouts rfsg_fusion_views_more rfsg_fusion_rollouts2; do
  [ -f runs/pretrain_$c/ckpt/ckpt.0001500.pt ] || OMP_NUM_THREADS=1 $RFSG pretrain --config configs/pretrain/$c.yaml
  val_moves runs/pretrain_$c/ckpt/ckpt.0001500.pt $c 101 easy,medium
done
# The compression learning beside the fusions (pretrain.fusion_also), against the fusions alone, both from the control
for c in rfsg_fusion_downstream rfsg_fusion_views_more2; do
  [ -f runs/pretrain_$c/ckpt/ckpt.0001500.pt ] || OMP_NUM_THREADS=1 $RFSG pretrain --config configs/pretrain/$c.yaml
  val_moves runs/pretrain_$c/ckpt/ckpt.0001500.pt $c 101 easy,medium
done
$PY benchmarks/paired_comparison.py --seeds 101 --a "the control above (the start)=$S/rfsg_fusion_views_more" \
  --b "+ 1,500 more, the fusions alone=$S/rfsg_fusion_views_more2" \
  --b "+ 1,500 more, the compression learning too=$S/rfsg_fusion_downstream" \
  --docs docs/results.md --snippet rfsg_fusion_downstream
# PPO from the first round's agent
for k in 200 350; do
  train_to configs/ppo/rfsg_fusion_rollouts.yaml runs/ppo/rfsg_fusion_rollouts $k
  val_moves runs/ppo/rfsg_fusion_rollouts/ckpt/ckpt.$(printf %07d $k).pt rfsg_rollouts_ppo_c$k 101,1 easy,medium
done
$PY benchmarks/paired_comparison.py --seeds 101,1 --a "350 updates from the first fit (shipped rfsg_ppo_64_v1)=$S/rfsg_fusion_ppo_c350" \
  --b "from the rollout fit, 200 updates=$S/rfsg_rollouts_ppo_c200" --b "from the rollout fit, 350 updates=$S/rfsg_rollouts_ppo_c350" \
  --docs docs/results.md --snippet rfsg_rollouts_ppo
# Kickstarting from FiLM with the encoder and the switch frozen, from the first round's agent
for k in 100 200; do
  train_to configs/ppo/rfsg_kickstart_frozen.yaml runs/ppo/rfsg_kickstart_frozen $k
  val_moves runs/ppo/rfsg_kickstart_frozen/ckpt/ckpt.$(printf %07d $k).pt rfsg_kick_frozen_c$k 101 easy,medium
done
$PY benchmarks/paired_comparison.py --seeds 101 --a "the agent fitted on its own frames (the start)=$S/rfsg_fusion_rollouts" \
  --b "kickstarted, encoder and switch frozen, 100 updates=$S/rfsg_kick_frozen_c100" \
  --b "kickstarted, encoder and switch frozen, 200 updates=$S/rfsg_kick_frozen_c200" --docs docs/results.md --snippet rfsg_kick_frozen
# The first PPO run carried on (train_to resumes runs/ppo/rfsg_fusion_film)
for k in 800 1000; do
  train_to configs/ppo/rfsg_fusion_film.yaml runs/ppo/rfsg_fusion_film $k
  val_moves runs/ppo/rfsg_fusion_film/ckpt/ckpt.$(printf %07d $k).pt rfsg_fusion_ppo_c$k 101 easy,medium
done
val_moves runs/ppo/rfsg_fusion_film/ckpt/ckpt.0000600.pt rfsg_fusion_ppo_c600 2 easy,medium
$PY benchmarks/paired_comparison.py --seeds 101 --a "+ 1,500 steps with the head's outputs (the start)=$S/rfsg_fusion_fit_heads" \
  --b "+ 1,500 more on the rendered views (control)=$S/rfsg_fusion_views_more" \
  --b "+ 1,500 on its own training episodes' frames=$S/rfsg_fusion_rollouts" \
  --b "+ a second round on that agent's frames=$S/rfsg_fusion_rollouts2" \
  --b "FiLM film_ppo_64_v1 (the teacher)=$S/film_ppo_64_v1" --docs docs/results.md --snippet rfsg_fusion_rollouts
OMP_NUM_THREADS=1 $PY benchmarks/fusion_fit_frames.py --teacher rfsg/data/checkpoints/film_ppo_64_v1.pt --frames-of $HEADS \
  --student "fit, 3,000 steps on the rendered views=runs/pretrain_rfsg_fusion_from_film/ckpt/ckpt.0003000.pt" \
  --student "+ 1,500 with the head's outputs=$HEADS" \
  --student "+ 1,500 more on the rendered views (control)=runs/pretrain_rfsg_fusion_views_more/ckpt/ckpt.0001500.pt" \
  --student "+ 1,500 on its own training episodes' frames=runs/pretrain_rfsg_fusion_rollouts/ckpt/ckpt.0001500.pt" \
  --student "+ a second round on that agent's frames=runs/pretrain_rfsg_fusion_rollouts2/ckpt/ckpt.0001500.pt" \
  --docs docs/results.md --snippet rfsg_fusion_rollouts
B=(); for k in 600 700 800 1000; do B+=(--b "$k updates=$S/rfsg_fusion_ppo_c$k"); done
$PY benchmarks/paired_comparison.py --seeds 101 --a "350 updates (shipped rfsg_ppo_64_v1)=$S/rfsg_fusion_ppo_c350" "${B[@]}" \
  --docs docs/results.md --snippet rfsg_ppo_longer
