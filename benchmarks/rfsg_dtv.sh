#!/bin/bash
# Issue 23, session 24: FGPrompt's reward (DistanceToView) for the shipped RFSG agent's PPO, in two arms run side by
# side: 400 more updates from rfsg_ppo_64_v3.pt (configs/ppo/rfsg_dtv_again.yaml, against session 22's
# rfsg_near05_again.yaml, which differs in the reward only) and v3's own last step with it
# (configs/ppo/rfsg_lr_decay_near05_dtv.yaml, against v3's run). Their 400-update checkpoints on the 100 val easy +
# medium episodes, greedy STOP at 0.5 and sampled moves, five seeds fixed before the runs, paired against v3's fp32
# checkpoint with the shares of wrong STOPs and runs that never STOP. Resumable: a finished step is skipped.
# ARM=NAME trains and measures only that arm (to run the two in parallel, one learner thread each).
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
for arm in ${ARM:-rfsg_dtv_again rfsg_lr_decay_near05_dtv}; do
  train_to configs/ppo/$arm.yaml runs/ppo/$arm 400
  val_moves runs/ppo/$arm/ckpt/ckpt.0000400.pt ${arm}_c400 101,1,2,3,4 easy,medium
  keep_curve runs/ppo/$arm docs/data/ppo/$arm
done
[ -n "${ARM:-}" ] && exit 0
c5() { moves_csvs 0.5 $1 101,1,2,3,4 easy,medium; }
$PY benchmarks/paired_comparison.py --outcomes --a "rfsg_ppo_64_v3 (fp32)=$(c5 rfsg_lr_decay_near05_c400)" \
  --b "+ 400 updates from v3, rate from 5e-5 (session 22)=$(c5 rfsg_near05_again_c400)" \
  --b "the same with FGPrompt's reward (DistanceToView)=$(c5 rfsg_dtv_again_c400)" \
  --b "v3's last step with FGPrompt's reward=$(c5 rfsg_lr_decay_near05_dtv_c400)" \
  --docs docs/results.md --snippet rfsg_dtv
$PY benchmarks/train_curve.py --run "+ 400 updates from v3 (session 22)=docs/data/ppo/rfsg_near05_again" \
  --run "the same with FGPrompt's reward=docs/data/ppo/rfsg_dtv_again" \
  --run "STOP label within 0.5 m (v3)=docs/data/ppo/rfsg_lr_decay_near05" \
  --run "v3's last step with FGPrompt's reward=docs/data/ppo/rfsg_lr_decay_near05_dtv" --block 100 \
  --docs docs/results.md --snippet rfsg_dtv_curve
# Did the reward make the agent face the goal view where it stands within 1 m? rfsg diagnose's search figures (val
# easy and medium, seed 101, sampled moves, no probes) for both arms beside v3's (session 22's traces)
for arm in rfsg_dtv_again rfsg_lr_decay_near05_dtv; do for d in easy medium; do
  diagnose_kept docs/data/diagnose/${arm}_c400_search.val_$d.json.gz runs/ppo/$arm/ckpt/ckpt.0000400.pt $d \
    --probe-episodes 0 --sample-moves
done; done
D=docs/data/diagnose
$PY benchmarks/diagnose_table.py --search --row "rfsg_ppo_64_v3, val easy=$D/rfsg_ppo_64_v3_search.val_easy.json.gz" \
  --row "rfsg_ppo_64_v3, val medium=$D/rfsg_ppo_64_v3_search.val_medium.json.gz" \
  --row "+ 400 updates from v3 with FGPrompt's reward, val easy=$D/rfsg_dtv_again_c400_search.val_easy.json.gz" \
  --row "+ 400 updates from v3 with FGPrompt's reward, val medium=$D/rfsg_dtv_again_c400_search.val_medium.json.gz" \
  --row "v3's last step with FGPrompt's reward, val easy=$D/rfsg_lr_decay_near05_dtv_c400_search.val_easy.json.gz" \
  --row "v3's last step with FGPrompt's reward, val medium=$D/rfsg_lr_decay_near05_dtv_c400_search.val_medium.json.gz" \
  --docs docs/results.md --snippet rfsg_dtv_search
