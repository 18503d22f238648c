#!/bin/bash
# Issue 23, session 25: the imitation term toward the expert, heavier, for the shipped RFSG agent's PPO, in two arms
# from rfsg_ppo_64_v3.pt run side by side, each against session 22's rfsg_near05_again.yaml (400 more updates from
# v3 with ppo.il_coef 0.5), which differs in one setting: the whole term 4 times heavier
# (configs/ppo/rfsg_il2_again.yaml, ppo.il_coef 2.0) and its steps within 1 m of the goal 5 times heavier
# (configs/ppo/rfsg_il_near_again.yaml, il.near_goal_weight 5); then, from what that arm did on medium, a third:
# a moves-only term on those steps, which leaves the STOP switch alone (configs/ppo/rfsg_il_near_moves_again.yaml,
# il.near_goal_moves_coef 1.0, and 3.0 beside it in configs/ppo/rfsg_il_near_moves3_again.yaml; 8.0 after them in
# configs/ppo/rfsg_il_near_moves8_again.yaml, started at the end of session 25). Their 400-update
# checkpoints on the 100 val easy + medium episodes, greedy STOP at 0.5 and sampled moves, five seeds fixed before the runs, paired against v3's fp32
# checkpoint with the shares of wrong STOPs and runs that never STOP; then rfsg diagnose's search figures: does
# the agent now face the goal view within 1 m? Resumable: a finished step is skipped.
# ARM=NAME trains and measures only that arm (to run two in parallel, one learner thread each).
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
ARMS="rfsg_il2_again rfsg_il_near_again rfsg_il_near_moves_again rfsg_il_near_moves3_again rfsg_il_near_moves8_again"
for arm in ${ARM:-$ARMS}; do
  train_to configs/ppo/$arm.yaml runs/ppo/$arm 400
  val_moves runs/ppo/$arm/ckpt/ckpt.0000400.pt ${arm}_c400 101,1,2,3,4 easy,medium
  keep_curve runs/ppo/$arm docs/data/ppo/$arm
  for d in easy medium; do
    diagnose_kept docs/data/diagnose/${arm}_c400_search.val_$d.json.gz runs/ppo/$arm/ckpt/ckpt.0000400.pt $d \
      --probe-episodes 0 --sample-moves
  done
done
[ -n "${ARM:-}" ] && exit 0
c5() { moves_csvs 0.5 $1 101,1,2,3,4 $2; }
# pooled, then each difficulty alone: the near-goal weight traded medium for easy
for d in easy,medium easy medium; do
  $PY benchmarks/paired_comparison.py --outcomes --a "rfsg_ppo_64_v3 (fp32)=$(c5 rfsg_lr_decay_near05_c400 $d)" \
    --b "+ 400 updates from v3, il_coef 0.5 (session 22)=$(c5 rfsg_near05_again_c400 $d)" \
    --b "the same with il_coef 2.0=$(c5 rfsg_il2_again_c400 $d)" \
    --b "the same with the steps within 1 m weighing 5 times more=$(c5 rfsg_il_near_again_c400 $d)" \
    --b "the same with a moves-only term within 1 m=$(c5 rfsg_il_near_moves_again_c400 $d)" \
    --b "the same with a moves-only term within 1 m, 3 times heavier=$(c5 rfsg_il_near_moves3_again_c400 $d)" \
    --b "the same with a moves-only term within 1 m, 8 times heavier=$(c5 rfsg_il_near_moves8_again_c400 $d)" \
    --docs docs/results.md --snippet rfsg_il_${d/,/_}
done
# the SPL of the moves-only arms against their control, the 400 more updates with il_coef 0.5 alone
$PY benchmarks/paired_comparison.py --outcomes --a "+ 400 updates from v3, il_coef 0.5 (session 22)=$(c5 rfsg_near05_again_c400 easy,medium)" \
  --b "the same with a moves-only term within 1 m=$(c5 rfsg_il_near_moves_again_c400 easy,medium)" \
  --b "the same with a moves-only term within 1 m, 3 times heavier=$(c5 rfsg_il_near_moves3_again_c400 easy,medium)" \
  --b "the same with a moves-only term within 1 m, 8 times heavier=$(c5 rfsg_il_near_moves8_again_c400 easy,medium)" \
  --docs docs/results.md --snippet rfsg_il_vs_control
$PY benchmarks/train_curve.py --run "+ 400 updates from v3, il_coef 0.5 (session 22)=docs/data/ppo/rfsg_near05_again" \
  --run "the same with il_coef 2.0=docs/data/ppo/rfsg_il2_again" \
  --run "the same with the steps within 1 m weighing 5 times more=docs/data/ppo/rfsg_il_near_again" \
  --run "the same with a moves-only term within 1 m=docs/data/ppo/rfsg_il_near_moves_again" \
  --run "the same with a moves-only term within 1 m, 3 times heavier=docs/data/ppo/rfsg_il_near_moves3_again" \
  --run "the same with a moves-only term within 1 m, 8 times heavier=docs/data/ppo/rfsg_il_near_moves8_again" --block 100 \
  --docs docs/results.md --snippet rfsg_il_curve
D=docs/data/diagnose
$PY benchmarks/diagnose_table.py --search --row "rfsg_ppo_64_v3, val easy=$D/rfsg_ppo_64_v3_search.val_easy.json.gz" \
  --row "rfsg_ppo_64_v3, val medium=$D/rfsg_ppo_64_v3_search.val_medium.json.gz" \
  --row "+ 400 updates from v3 with il_coef 2.0, val easy=$D/rfsg_il2_again_c400_search.val_easy.json.gz" \
  --row "+ 400 updates from v3 with il_coef 2.0, val medium=$D/rfsg_il2_again_c400_search.val_medium.json.gz" \
  --row "+ 400 updates from v3, near-goal weight 5, val easy=$D/rfsg_il_near_again_c400_search.val_easy.json.gz" \
  --row "+ 400 updates from v3, near-goal weight 5, val medium=$D/rfsg_il_near_again_c400_search.val_medium.json.gz" \
  --row "+ 400 updates from v3, moves-only term within 1 m, val easy=$D/rfsg_il_near_moves_again_c400_search.val_easy.json.gz" \
  --row "+ 400 updates from v3, moves-only term within 1 m, val medium=$D/rfsg_il_near_moves_again_c400_search.val_medium.json.gz" \
  --row "+ 400 updates from v3, moves-only term within 1 m x3, val easy=$D/rfsg_il_near_moves3_again_c400_search.val_easy.json.gz" \
  --row "+ 400 updates from v3, moves-only term within 1 m x3, val medium=$D/rfsg_il_near_moves3_again_c400_search.val_medium.json.gz" \
  --row "+ 400 updates from v3, moves-only term within 1 m x8, val easy=$D/rfsg_il_near_moves8_again_c400_search.val_easy.json.gz" \
  --row "+ 400 updates from v3, moves-only term within 1 m x8, val medium=$D/rfsg_il_near_moves8_again_c400_search.val_medium.json.gz" \
  --docs docs/results.md --snippet rfsg_il_search
