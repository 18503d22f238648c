#!/bin/bash
# The shipped FiLM agent fine-tuned on by its own recipe on 1-10 m goals with 300-step training episodes
# (configs/ppo/film_ppo_far.yaml; its PPO had 1-5 m goals, the hard episodes are 5-10 m), 400 updates, measured
# on all 150 val episodes with greedy STOP at 0.5 and sampled moves, seed 101, paired against the shipped agent
# (docs/results.md, "On to the far goals"). Resumable: a finished step is skipped, a killed run resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
C=runs/ppo/film_ppo_far/ckpt/ckpt.0000400.pt
[ -f $S/film_ppo_far_c400/t0.5_moves_s101_hard/episodes.csv ] || train_to configs/ppo/film_ppo_far.yaml runs/ppo/film_ppo_far 400
val_moves $C film_ppo_far_c400 101 easy,medium,hard
val_moves rfsg/data/checkpoints/film_ppo_64_v1.pt film_ppo_64_v1 101 easy,medium,hard
$PY benchmarks/paired_comparison.py --seeds 101 --difficulties easy,medium,hard --a "film_ppo_64_v1=$S/film_ppo_64_v1" \
  --b "+ 400 updates on 1-10 m goals=$S/film_ppo_far_c400" --docs docs/results.md --snippet film_far
$PY benchmarks/train_curve.py --run "FiLM from film_ppo_64_v1, 1-10 m goals=docs/data/ppo/film_ppo_far" --block 100 \
  --docs docs/results.md --snippet film_far
