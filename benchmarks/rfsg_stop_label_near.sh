#!/bin/bash
# Issue 23, session 21: rfsg_ppo_64_v2's run (configs/ppo/rfsg_lr_decay.yaml) again with the switch's STOP label
# positive only inside the success radius, within 0.5 m and 0.75 m (configs/ppo/rfsg_lr_decay_near05.yaml,
# rfsg_lr_decay_near075.yaml, env.stop_label_distance), because v2's wrong STOPs sit just outside the radius
# (benchmarks/miss_distances.py). Their 400-update checkpoints on the 100 val easy + medium episodes, greedy STOP
# at 0.5 and sampled moves, five seeds, paired against v2's fp32 checkpoint with the shares of wrong STOPs and of
# runs that never STOP, and where their misses end. Needs benchmarks/rfsg_lr_decay.sh's and rfsg_stop_coef.sh's
# val runs. Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
for arm in rfsg_lr_decay_near05 rfsg_lr_decay_near075; do
  train_to configs/ppo/$arm.yaml runs/ppo/$arm 400
  val_moves runs/ppo/$arm/ckpt/ckpt.0000400.pt ${arm}_c400 101,1,2,3,4 easy,medium
  keep_curve runs/ppo/$arm docs/data/ppo/$arm
done
c5() { moves_csvs ${2:-0.5} $1 101,1,2,3,4 easy,medium; }
$PY benchmarks/paired_comparison.py --outcomes --a "rfsg_ppo_64_v2 (fp32)=$(c5 rfsg_lr_decay_c400)" \
  --b "the same with the STOP label within 0.5 m=$(c5 rfsg_lr_decay_near05_c400)" \
  --b "the same with the STOP label within 0.75 m=$(c5 rfsg_lr_decay_near075_c400)" \
  --b "the same with the STOP term off, threshold 0.3=$(c5 rfsg_lr_decay_stop0_c400 0.3)" \
  --docs docs/results.md --snippet rfsg_stop_label_near
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --outcomes --a "FiLM film_ppo_64_v1 (fp32)=$S/ppo_film_v2_c2000" \
  --b "RFSG, the STOP label within 0.5 m (fp32)=$S/rfsg_lr_decay_near05_c400" --b "rfsg_ppo_64_v2 (fp32)=$S/rfsg_lr_decay_c400" \
  --docs docs/results.md --snippet rfsg_near05_vs_film
$PY benchmarks/miss_distances.py --seeds 101,1,2,3,4 --agent "rfsg_ppo_64_v2 (fp32)=$S/rfsg_lr_decay_c400" \
  --agent "STOP label within 0.5 m=$S/rfsg_lr_decay_near05_c400" --agent "STOP label within 0.75 m=$S/rfsg_lr_decay_near075_c400" \
  --agent "STOP term off, threshold 0.3=$(c5 rfsg_lr_decay_stop0_c400 0.3)" --docs docs/results.md --snippet rfsg_stop_label_near_misses
$PY benchmarks/train_curve.py --run "rate decayed (v2)=docs/data/ppo/rfsg_lr_decay" \
  --run "STOP label within 0.5 m=docs/data/ppo/rfsg_lr_decay_near05" \
  --run "STOP label within 0.75 m=docs/data/ppo/rfsg_lr_decay_near075" --block 100 --docs docs/results.md \
  --snippet rfsg_stop_label_near_curve
# The STOP label within 0.5 m beat v2 beyond noise on val (above): shipped as rfsg_ppo_64_v3, measured once on
# test, and what its scene graph does (F_env zeroed on the same val episodes and seed, F_env's share)
N=rfsg_ppo_64_v3; C=rfsg/data/checkpoints/$N.pt
ship runs/ppo/rfsg_lr_decay_near05/ckpt/ckpt.0000400.pt $N "rfsg pretrain --config configs/pretrain/rfsg_fusion_from_film.yaml && \
rfsg train --config configs/ppo/rfsg_fusion_film.yaml train.total_frames=768000 && rfsg snapshot \
runs/ppo/rfsg_fusion_film/ckpt/ckpt.0001500.pt --out rfsg/data/checkpoints/wip/rfsg_fusion_ppo_wip.pt --set \
model.stop_threshold=0.5 && rfsg train --config configs/ppo/rfsg_lr_decay_near05.yaml" 10 0.7
card_table $N
split_table rfsg_ppo_v3 rfsg_ppo_64_v2=rfsg_ppo_64_v2 $N=$N film_ppo_64_v1=film_ppo_64_v1
$PY benchmarks/card_figures.py --docs
graph_check $C $N $S/rfsg_lr_decay_near05_c400 rfsg_ppo_v3_graph
# FiLM by the same label, so that the two agents differ only in what the paper changes: FiLM's decayed-rate run
# (configs/ppo/film_ppo_lr_decay.yaml, session 18) with the STOP label within 0.5 m, from film_ppo_64_v1.pt, on
# FiLM's three seeds, paired against its start and against the decayed-rate run without the label
train_to configs/ppo/film_lr_decay_near05.yaml runs/ppo/film_lr_decay_near05 400
val_moves runs/ppo/film_lr_decay_near05/ckpt/ckpt.0000400.pt film_lr_decay_near05_c400 101,1,2 easy,medium
keep_curve runs/ppo/film_lr_decay_near05 docs/data/ppo/film_lr_decay_near05
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --outcomes --a "FiLM film_ppo_64_v1 (fp32)=$S/ppo_film_v2_c2000" \
  --b "the same, 400 updates with the rate decayed (session 18)=$S/film_lr_decay_c400" \
  --b "the same with the STOP label within 0.5 m=$S/film_lr_decay_near05_c400" \
  --b "RFSG, the STOP label within 0.5 m (rfsg_ppo_64_v3, fp32)=$S/rfsg_lr_decay_near05_c400" \
  --docs docs/results.md --snippet film_stop_label_near
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "FiLM with the STOP label within 0.5 m (fp32)=$S/film_lr_decay_near05_c400" \
  --b "RFSG with the STOP label within 0.5 m (rfsg_ppo_64_v3, fp32)=$S/rfsg_lr_decay_near05_c400" \
  --docs docs/results.md --snippet rfsg_film_same_label
