#!/bin/bash
# Issue 23, session 18: the STOP switches on the same frames (benchmarks/switch_frames.py), on the FiLM agent's
# and on the RFSG agent's own val episodes, and the fusion fit with the switch's own term
# (configs/pretrain/rfsg_fusion_switch.yaml) against the same fit without it, paired on the 100 val easy +
# medium episodes. Needs the runs of benchmarks/rfsg_fusion_rollouts.sh. Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
C=rfsg/data/checkpoints
[ -f runs/pretrain_rfsg_fusion_switch/ckpt/ckpt.0001500.pt ] || OMP_NUM_THREADS=1 $RFSG pretrain --config configs/pretrain/rfsg_fusion_switch.yaml
val_moves runs/pretrain_rfsg_fusion_switch/ckpt/ckpt.0001500.pt rfsg_fusion_switch 101 easy,medium
$PY benchmarks/paired_comparison.py --seeds 101 --a "fit on its own frames (rfsg_fusion_rollouts.yaml)=$S/rfsg_fusion_rollouts" \
  --b "the same with the switch term (rfsg_fusion_switch.yaml)=$S/rfsg_fusion_switch" --docs docs/results.md --snippet rfsg_fusion_switch
V1=$(retired rfsg_ppo_64_v1 ca882db)  # retired in session 19
A=(--agent "FiLM film_ppo_64_v1=$C/film_ppo_64_v1.pt" --agent "FiLM before PPO (film_grounded_64_v2)=$C/film_grounded_64_v2.pt"
   --agent "RFSG fitted on its own frames, before PPO=runs/pretrain_rfsg_fusion_rollouts/ckpt/ckpt.0001500.pt"
   --agent "the same fit with the switch term=runs/pretrain_rfsg_fusion_switch/ckpt/ckpt.0001500.pt"
   --agent "RFSG rfsg_ppo_64_v1 (350 PPO updates)=$V1")
OMP_NUM_THREADS=1 $PY benchmarks/switch_frames.py --frames-of $C/film_ppo_64_v1.pt "${A[@]}" --frames 8000 \
  --refit-on runs/pairs_v1_64_shared_view/rollouts_40000_b61cf00b9a.npz --docs docs/results.md --snippet film_frames
OMP_NUM_THREADS=1 $PY benchmarks/switch_frames.py --frames-of $V1 "${A[@]}" --frames 8000 \
  --docs docs/results.md --snippet rfsg_frames
