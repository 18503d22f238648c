#!/bin/bash
# PPO fine-tuning of the imitation agents on their own states (issue 22: they get lost, and imitation of the
# searching expert did not teach the search; issue 23: the RFSG agent). configs/ppo/film_v2_moves_il.yaml
# starts from film_grounded_64_v2.pt, configs/ppo/rfsg_v1_moves_il.yaml from rfsg_grounded_64_v1.pt: rollouts
# act as the agents are evaluated (greedy STOP, sampled moves), PPO trains the moves only, plus the imitation
# term on the rollout's own states. The listed checkpoints of each run are measured on the 100 val easy +
# medium episodes with greedy STOP and sampled moves, seeds 101, 1 and 2 (rfsg eval; per-episode files in
# docs/data/stop_threshold/NAME/), paired against the start (benchmarks/paired_comparison.py), and the training
# curves are written from the runs' metrics.jsonl (copied to docs/data/ppo/). Resumable: a finished step is
# skipped, a killed run resumes. FiLM trained at about 250 frames/s on one core of session 14's 2-vCPU machine.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
measure() { val_moves $1 $2 101,1,2 easy,medium; }  # CHECKPOINT FOLDER: three seeds, val easy + medium
# config:run name:updates to train:checkpoints to measure (8 envs x 64 steps = 512 frames an update). The
# moves-only arm without the imitation term (film_v2_moves.yaml) was stopped by hand at update 95 (its committed
# metrics); it is trained to 100 here and only its training curve is tabled.
for spec in film_v2_moves:-:100: film_v2_moves_il:ppo_film_v2:2400:200,400,800,1200,1600,2000,2400 rfsg_v1_moves_il:ppo_rfsg_v1:400:400; do
  IFS=: read -r arm name updates measured <<< "$spec"
  run=runs/ppo/$arm
  train_to configs/ppo/$arm.yaml $run $updates
  for k in ${measured//,/ }; do measure $run/ckpt/ckpt.$(printf %07d "$k").pt ${name}_c$k; done
  keep_curve $run docs/data/ppo/$arm
done
measure rfsg/data/checkpoints/rfsg_grounded_64_v1.pt rfsg_v1_moves
# Ship the chosen FiLM checkpoint (the highest val SR, then SPL: 2,000 updates) and measure it once on test.
N=film_ppo_64_v1; C=rfsg/data/checkpoints/$N.pt; E=docs/data/eval
ship runs/ppo/film_v2_moves_il/ckpt/ckpt.0002000.pt $N "rfsg train --config configs/ppo/film_v2_moves_il.yaml train.total_frames=1024000" 4 0.75
diagnose_moves $C ${N}_moves
diagnose_moves rfsg/data/checkpoints/film_grounded_64_v2.pt film_grounded_64_v2_moves
card_table $N
split_table ppo film_grounded_64_v2=film_grounded_64_v2 $N=$N
$PY benchmarks/card_figures.py --docs
film=(); for k in 200 400 800 1200 1600 2000 2400; do film+=(--b "PPO, $((k * 512)) frames=$S/ppo_film_v2_c$k"); done
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "film_grounded_64_v2=$S/film_v2" "${film[@]}" \
  --docs docs/results.md --snippet ppo_film_v2
for page in docs/results.md rfsg/data/checkpoints/wip/rfsg_ppo_64_wip.md; do
  $PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "rfsg_grounded_64_v1=$S/rfsg_v1_moves" \
    --b "PPO, 204800 frames=$S/ppo_rfsg_v1_c400" --docs $page --snippet ppo_rfsg_v1
done
$PY benchmarks/train_curve.py --run "FiLM from v2, moves only=docs/data/ppo/film_v2_moves" --block 25 \
  --docs docs/results.md --snippet ppo_drift
$PY benchmarks/train_curve.py --run "FiLM from v2, + imitation term=docs/data/ppo/film_v2_moves_il" \
  --run "RFSG from v1, + imitation term=docs/data/ppo/rfsg_v1_moves_il" --block 200 --docs docs/results.md --snippet ppo
PYTHON=$PY benchmarks/diagnose_docs.sh
