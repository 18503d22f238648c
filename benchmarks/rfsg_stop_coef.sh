#!/bin/bash
# Issue 23, session 20: rfsg_ppo_64_v2's run (configs/ppo/rfsg_lr_decay.yaml: the 1,500-update checkpoint, 400
# updates with the rate decayed to 0) again with the supervision loss's STOP term weighted 5 times
# (configs/ppo/rfsg_lr_decay_stop5.yaml, train.stop_coef), because v2 stops wrongly more often than FiLM, and
# then, since that raised the wrong STOPs, at a fifth (rfsg_lr_decay_stop02.yaml) and off (rfsg_lr_decay_stop0.yaml). Their
# checkpoints on the 100 val easy + medium episodes, greedy STOP at 0.5 and sampled moves, three seeds, paired
# against v2's fp32 checkpoint with the shares of wrong STOPs and of runs that never STOP. Needs
# benchmarks/rfsg_lr_decay.sh's val runs. Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
for arm in rfsg_lr_decay_stop5 rfsg_lr_decay_stop02 rfsg_lr_decay_stop0; do
  train_to configs/ppo/$arm.yaml runs/ppo/$arm 400
  val_moves runs/ppo/$arm/ckpt/ckpt.0000400.pt ${arm}_c400 101,1,2 easy,medium
  keep_curve runs/ppo/$arm docs/data/ppo/$arm
done
A=$S/rfsg_lr_decay_stop5_c400 B=$S/rfsg_lr_decay_stop02_c400 Z=$S/rfsg_lr_decay_stop0_c400
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --outcomes --a "rfsg_ppo_64_v2 (rate decayed, 400 updates, fp32)=$S/rfsg_lr_decay_c400" \
  --b "the same with the STOP term x5 (train.stop_coef 5)=$A" --b "the same with the STOP term x0.2=$B" \
  --b "the same with the STOP term off (x0)=$Z" --b "the same with the encoder at 0.1 (session 19)=$S/rfsg_lr_decay_encoder01_c400" \
  --b "the 1,500-update start=$S/rfsg_fusion_ppo_c1500" --b "FiLM film_ppo_64_v1 (fp32)=$S/ppo_film_v2_c2000" \
  --docs docs/results.md --snippet rfsg_stop_coef
$PY benchmarks/train_curve.py --run "rate decayed (v2)=docs/data/ppo/rfsg_lr_decay" \
  --run "rate decayed, STOP term x5=docs/data/ppo/rfsg_lr_decay_stop5" \
  --run "rate decayed, STOP term x0.2=docs/data/ppo/rfsg_lr_decay_stop02" \
  --run "rate decayed, STOP term off=docs/data/ppo/rfsg_lr_decay_stop0" --block 100 --docs docs/results.md --snippet rfsg_stop_coef_curve
# The term at a fifth was above v2 in SR and below it in wrong STOPs, both within noise, over three seeds: seeds 3
# and 4 added (decided after seeing the three-seed table), against v2's five
val_moves runs/ppo/rfsg_lr_decay_stop02/ckpt/ckpt.0000400.pt rfsg_lr_decay_stop02_c400 3,4 easy,medium
$PY benchmarks/paired_comparison.py --seeds 101,1,2,3,4 --outcomes --a "rfsg_ppo_64_v2 (fp32)=$S/rfsg_lr_decay_c400" \
  --b "the same with the STOP term x0.2=$B" --docs docs/results.md --snippet rfsg_stop02_seeds5
# Session 21: the term off over five seeds too (3 and 4 decided after its three-seed table), and at STOP threshold
# 0.3, since it runs to the step limit twice as often as v2; then where each arm's misses end
Z0=runs/ppo/rfsg_lr_decay_stop0/ckpt/ckpt.0000400.pt
val_moves $Z0 rfsg_lr_decay_stop0_c400 3,4 easy,medium
val_moves_at 0.3 $Z0 rfsg_lr_decay_stop0_c400 101,1,2,3,4 easy,medium
$PY benchmarks/paired_comparison.py --outcomes --a "rfsg_ppo_64_v2 (fp32)=$(moves_csvs 0.5 rfsg_lr_decay_c400 101,1,2,3,4 easy,medium)" \
  --b "the same with the STOP term off=$(moves_csvs 0.5 rfsg_lr_decay_stop0_c400 101,1,2,3,4 easy,medium)" \
  --b "the same with the STOP term off, threshold 0.3=$(moves_csvs 0.3 rfsg_lr_decay_stop0_c400 101,1,2,3,4 easy,medium)" \
  --b "the same with the STOP term x0.2=$(moves_csvs 0.5 rfsg_lr_decay_stop02_c400 101,1,2,3,4 easy,medium)" \
  --docs docs/results.md --snippet rfsg_stop0_seeds5
$PY benchmarks/miss_distances.py --seeds 101,1,2 --agent "rfsg_ppo_64_v2 (fp32)=$S/rfsg_lr_decay_c400" \
  --agent "FiLM film_ppo_64_v1 (fp32)=$S/ppo_film_v2_c2000" --agent "STOP term x5=$A" --agent "STOP term x0.2=$B" \
  --agent "STOP term off=$Z" --agent "STOP term off, threshold 0.3=$(moves_csvs 0.3 rfsg_lr_decay_stop0_c400 101,1,2 easy,medium)" \
  --docs docs/results.md --snippet rfsg_stop_misses
