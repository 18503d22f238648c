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
# The same with the stop switch frozen (configs/ppo/film_ppo_far_frozen.yaml: train.frozen = encoder, supervision)
F=runs/ppo/film_ppo_far_frozen/ckpt
for k in 200 400; do
  [ -f $S/film_far_frozen_c$k/t0.5_moves_s101_hard/episodes.csv ] || train_to configs/ppo/film_ppo_far_frozen.yaml runs/ppo/film_ppo_far_frozen $k
  val_moves $F/ckpt.$(printf %07d $k).pt film_far_frozen_c$k 101 easy,medium,hard
done
$PY benchmarks/paired_comparison.py --seeds 101 --difficulties easy,medium,hard --a "film_ppo_64_v1=$S/film_ppo_64_v1" \
  --b "+ 400 updates on 1-10 m goals=$S/film_ppo_far_c400" --b "the same, switch frozen, 200 updates=$S/film_far_frozen_c200" \
  --b "the same, switch frozen, 400 updates=$S/film_far_frozen_c400" --docs docs/results.md --snippet film_far_frozen
keep_curve runs/ppo/film_ppo_far_frozen docs/data/ppo/film_ppo_far_frozen
$PY benchmarks/train_curve.py --run "FiLM from film_ppo_64_v1, 1-10 m goals, switch frozen=docs/data/ppo/film_ppo_far_frozen" --block 100 \
  --docs docs/results.md --snippet film_far_frozen
# The shipped RFSG agent the same way (configs/ppo/rfsg_ppo_far_frozen.yaml), 200 updates
[ -f $S/rfsg_far_frozen_c200/t0.5_moves_s101_hard/episodes.csv ] || train_to configs/ppo/rfsg_ppo_far_frozen.yaml runs/ppo/rfsg_ppo_far_frozen 200
val_moves runs/ppo/rfsg_ppo_far_frozen/ckpt/ckpt.0000200.pt rfsg_far_frozen_c200 101 easy,medium,hard
val_moves $(retired rfsg_ppo_64_v1 ca882db) rfsg_ppo_64_v1 101 easy,medium,hard
$PY benchmarks/paired_comparison.py --seeds 101 --difficulties easy,medium,hard --a "rfsg_ppo_64_v1=$S/rfsg_ppo_64_v1" \
  --b "+ 200 updates on 1-10 m goals, switch frozen=$S/rfsg_far_frozen_c200" --docs docs/results.md --snippet rfsg_far_frozen
