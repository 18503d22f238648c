#!/bin/bash
# The component ablation of issue 23 item 4 at one fixed budget (configs/ablations/grounded/): for each of
# the four rows of Tab. III, 1,000 steps of shared-view pretraining from the FiLM snapshot, 81,920 grounded
# DAgger frames, then rfsg diagnose on the 100 val easy + medium episodes; the table goes into
# docs/results.md (diagnose_table:components). Resumable: a finished step is skipped, a killed one resumes.
# About 45 minutes on session 15's 2-vCPU AMD EPYC (each DAgger arm about 9); run it alone (the learners use both threads).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
RFSG=${RFSG:-rfsg}
export PYTHONUNBUFFERED=1
C=configs/ablations/grounded
again() { [ -f "$1/ckpt/latest.pt" ] && echo --resume || true; }  # resume a killed step, start a new one
for pre in baseline fusion fusion_distill; do
  [ -f runs/ablation/pretrain_$pre/ckpt/ckpt.0001000.pt ] ||
    $RFSG pretrain --config $C/pretrain_$pre.yaml $(again runs/ablation/pretrain_$pre)
done
for arm in baseline fusion fusion_distill full; do
  last=runs/ablation/il_$arm/ckpt/ckpt.0000160.pt  # 81,920 frames = 160 updates of 8 envs x 64 steps
  [ -f $last ] || $RFSG train --config $C/il_$arm.yaml $(again runs/ablation/il_$arm)
  for d in easy medium; do
    out=runs/ablation/diag_$arm.val_$d.json
    [ -f $out ] || OMP_NUM_THREADS=1 $RFSG diagnose --checkpoint $last --split val --difficulty $d --json $out
  done
done
row() { echo "$1=runs/ablation/diag_$2.val_easy.json,runs/ablation/diag_$2.val_medium.json"; }
$PY benchmarks/diagnose_table.py --docs docs/results.md --snippet components \
  --row "$(row "baseline (FGPrompt)" baseline)" --row "$(row "+ fusion (SCA + WDM)" fusion)" \
  --row "$(row "+ self-distillation" fusion_distill)" --row "$(row "+ scene graph (the full method)" full)"
