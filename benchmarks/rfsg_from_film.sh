#!/bin/bash
# Issue 23, the RFSG agent: can it learn what PPO taught the FiLM agent (session 15)? From the committed
# 400-update RFSG PPO snapshot (rfsg/data/checkpoints/wip/rfsg_ppo_64_wip.pt, benchmarks/ppo_finetune.sh):
#   - kickstarting: the PPO fine-tune with the imitation term labelled by film_ppo_64_v1.pt (il.teacher,
#     configs/ppo/rfsg_kickstart_film.yaml);
#   - distillation: DAgger with beta 0 and the same teacher (configs/il/rfsg_distill_film.yaml);
#   - more of the same PPO recipe (configs/ppo/rfsg_v1_moves_il.yaml carried on with --resume);
#   - the same 400-update agent with the scene graph zeroed, and at STOP threshold 0.3.
# Each is measured on the 100 val easy + medium episodes with greedy STOP and sampled moves, seed 101 (rfsg
# eval; per-episode files in docs/data/stop_threshold/NAME/), paired against the 400-update agent
# (benchmarks/paired_comparison.py). Resumable: a finished step is skipped, a killed run resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
measure() { val_moves $1 $2 101 easy,medium "${@:3}"; }  # CHECKPOINT FOLDER [OVERRIDES...]
# The committed runs used the fp32 400- and 800-update checkpoints, since pruned by train.keep_checkpoints; the
# 400-update one lives on as its fp16 snapshot, and the 800-update one is rebuilt if it is gone.
START=rfsg/data/checkpoints/wip/rfsg_ppo_64_wip.pt
C800=runs/ppo/keep/rfsg_v1_moves_il_c800.pt
train_to configs/ppo/rfsg_kickstart_film.yaml runs/ppo/rfsg_kickstart_film 560
train_to configs/il/rfsg_distill_film.yaml runs/il/rfsg_distill_film 160
if [ ! -f $C800 ]; then
  train_to configs/ppo/rfsg_v1_moves_il.yaml runs/ppo/rfsg_v1_moves_il 800
  mkdir -p runs/ppo/keep && cp runs/ppo/rfsg_v1_moves_il/ckpt/ckpt.0000800.pt $C800
fi
for k in 200 560; do measure runs/ppo/rfsg_kickstart_film/ckpt/ckpt.0000$k.pt rfsg_kickstart_c$k; done
measure runs/il/rfsg_distill_film/ckpt/ckpt.0000160.pt rfsg_distill_c160
measure $C800 ppo_rfsg_v1_c800
measure $START ppo_rfsg_v1_c400_graph_zero model.graph_zero=true
$PY benchmarks/stop_threshold.py --checkpoint $START --thresholds 0.3,0.5 --moves-seeds 101 --out $S/ppo_rfsg_v1_c400 \
  --docs docs/results.md --snippet rfsg_c400_threshold
for arm in rfsg_kickstart_film:runs/ppo rfsg_distill_film:runs/il; do
  keep_curve ${arm#*:}/${arm%%:*} docs/data/ppo/${arm%%:*}
done
$PY benchmarks/paired_comparison.py --seeds 101 --a "RFSG PPO, 400 updates=$S/ppo_rfsg_v1_c400" \
  --b "+ 200 updates kickstarted by FiLM=$S/rfsg_kickstart_c200" --b "+ 560 updates kickstarted by FiLM=$S/rfsg_kickstart_c560" \
  --b "+ 160 updates distilled from FiLM=$S/rfsg_distill_c160" --b "+ 400 updates of the same PPO=$S/ppo_rfsg_v1_c800" \
  --b "the same, graph zeroed=$S/ppo_rfsg_v1_c400_graph_zero" --docs docs/results.md --snippet rfsg_from_film
$PY benchmarks/train_curve.py --run "kickstarted by FiLM=docs/data/ppo/rfsg_kickstart_film" \
  --run "distilled from FiLM=docs/data/ppo/rfsg_distill_film" --block 80 --docs docs/results.md --snippet rfsg_from_film
$PY benchmarks/teacher_gap.py --config configs/ppo/rfsg_kickstart_film.yaml --student "start: RFSG PPO, 400 updates=$START" \
  --student "+ 200 updates kickstarted=runs/ppo/rfsg_kickstart_film/ckpt/ckpt.0000200.pt" \
  --student "+ 560 updates kickstarted=runs/ppo/rfsg_kickstart_film/ckpt/ckpt.0000560.pt" \
  --student "+ 160 updates distilled=runs/il/rfsg_distill_film/ckpt/ckpt.0000160.pt" --docs docs/results.md --snippet rfsg_from_film
