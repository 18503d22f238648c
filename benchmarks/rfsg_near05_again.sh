#!/bin/bash
# Issue 23, session 22: what rfsg_ppo_64_v3's misses on val are, and four arms from it.
# 1. The STOP label one step tighter than v3's, within 0.3 m (configs/ppo/rfsg_lr_decay_near03.yaml, v3's run with
#    env.stop_label_distance 0.3). Stopped by hand at 115 updates, its training SR at 0.07 over updates 101-115 (0.46 over 1-100);
#    docs/data/ppo/rfsg_lr_decay_near03 keeps those 115 updates. Its 100-update checkpoint on the val easy + medium
#    episodes, seed 101.
# 2. rfsg diagnose's search figures for v3 and for FiLM's film_ppo_64_v1 (val easy and medium, seed 101, no probes).
# 3. Three arms from v3 itself, 400 updates each, the rate decayed from 5e-5 (configs/ppo/rfsg_near05_again.yaml),
#    the same with 40% of the training episodes started inside the success distance
#    (configs/ppo/rfsg_near05_again_starts04.yaml), and the same with 500-step training episodes
#    (configs/ppo/rfsg_near05_again_steps500.yaml), on the val easy + medium episodes, five seeds, paired against
#    v3's fp32 checkpoint (benchmarks/rfsg_stop_label_near.sh's val runs). Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
train_to configs/ppo/rfsg_lr_decay_near03.yaml runs/ppo/rfsg_lr_decay_near03 100
val_moves runs/ppo/rfsg_lr_decay_near03/ckpt/ckpt.0000100.pt rfsg_lr_decay_near03_c100 101 easy,medium
keep_curve runs/ppo/rfsg_lr_decay_near03 docs/data/ppo/rfsg_lr_decay_near03
for a in rfsg_ppo_64_v3 film_ppo_64_v1; do for d in easy medium; do
  diagnose_kept docs/data/diagnose/${a}_search.val_$d.json.gz rfsg/data/checkpoints/$a.pt $d --probe-episodes 0 --sample-moves
done; done
out=docs/data/diagnose/rfsg_ppo_64_v3_greedy_search.val_easy.json.gz  # greedy moves too: the guard's mode
diagnose_kept $out rfsg/data/checkpoints/rfsg_ppo_64_v3.pt easy --probe-episodes 0
$PY benchmarks/diagnose_table.py --search --row "rfsg_ppo_64_v3, val easy=docs/data/diagnose/rfsg_ppo_64_v3_search.val_easy.json.gz" \
  --row "rfsg_ppo_64_v3, val medium=docs/data/diagnose/rfsg_ppo_64_v3_search.val_medium.json.gz" \
  --row "rfsg_ppo_64_v3 greedy, val easy=$out" \
  --row "FiLM film_ppo_64_v1, val easy=docs/data/diagnose/film_ppo_64_v1_search.val_easy.json.gz" \
  --row "FiLM film_ppo_64_v1, val medium=docs/data/diagnose/film_ppo_64_v1_search.val_medium.json.gz" \
  --docs docs/results.md --snippet rfsg_v3_search
for arm in rfsg_near05_again rfsg_near05_again_starts04 rfsg_near05_again_steps500; do
  train_to configs/ppo/$arm.yaml runs/ppo/$arm 400
  val_moves runs/ppo/$arm/ckpt/ckpt.0000400.pt ${arm}_c400 101,1,2,3,4 easy,medium
  keep_curve runs/ppo/$arm docs/data/ppo/$arm
done
c5() { moves_csvs 0.5 $1 101,1,2,3,4 easy,medium; }
$PY benchmarks/paired_comparison.py --outcomes --a "rfsg_ppo_64_v3 (fp32)=$(c5 rfsg_lr_decay_near05_c400)" \
  --b "+ 400 updates from v3, rate from 5e-5=$(c5 rfsg_near05_again_c400)" \
  --b "the same, 40% near starts=$(c5 rfsg_near05_again_starts04_c400)" \
  --b "the same, 500-step training episodes=$(c5 rfsg_near05_again_steps500_c400)" \
  --b "the STOP label within 0.3 m, 100 updates, seed 101 only=$(moves_csvs 0.5 rfsg_lr_decay_near03_c100 101 easy,medium)" \
  --docs docs/results.md --snippet rfsg_v3_again
$PY benchmarks/train_curve.py --run "STOP label within 0.5 m (v3)=docs/data/ppo/rfsg_lr_decay_near05" \
  --run "STOP label within 0.3 m=docs/data/ppo/rfsg_lr_decay_near03" \
  --run "+ 400 updates from v3=docs/data/ppo/rfsg_near05_again" \
  --run "the same, 40% near starts=docs/data/ppo/rfsg_near05_again_starts04" \
  --run "the same, 500-step training episodes=docs/data/ppo/rfsg_near05_again_steps500" --block 100 --docs docs/results.md \
  --snippet rfsg_v3_again_curve
