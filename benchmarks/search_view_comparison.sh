#!/bin/bash
# Issue 22's searching expert with the view rule, at a fixed budget from film_grounded_64_v2.pt: 81,920 DAgger
# frames with env.search_view_yaw=60 (configs/il/grounded/film_search_view.yaml) against the same frames and seed
# with the plain expert (film_continue_v2.yaml), then rfsg diagnose (greedy) on the 100 val easy + medium
# episodes and rfsg eval with sampled moves on the same episodes; the tables go into docs/results.md
# (diagnose_table:search_view, stop_threshold:search_view_*). Resumable: a finished step is skipped, a killed
# one resumes. About 45 minutes on 2 vCPUs alone.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
RFSG=${RFSG:-rfsg}
export PYTHONUNBUFFERED=1
again() { [ -f "$1/ckpt/latest.pt" ] && echo --resume || true; }
for arm in film_continue_v2 film_search_view; do
  last=runs/grounded/$arm/ckpt/ckpt.0000160.pt  # 81,920 frames = 160 updates of 8 envs x 64 steps
  [ -f $last ] || $RFSG train --config configs/il/grounded/$arm.yaml $(again runs/grounded/$arm)
  for d in easy medium; do
    out=runs/grounded/diag_$arm.val_$d.json
    [ -f $out ] || OMP_NUM_THREADS=1 $RFSG diagnose --checkpoint $last --split val --difficulty $d --probe-episodes 20 --json $out
  done
  OMP_NUM_THREADS=1 $PY benchmarks/stop_threshold.py --checkpoint $last --thresholds 0.5 --moves-seeds 101 \
    --out runs/grounded/moves_$arm --docs docs/results.md --snippet search_view_$arm
done
row() { echo "$1=runs/grounded/diag_$2.val_easy.json,runs/grounded/diag_$2.val_medium.json"; }
$PY benchmarks/diagnose_table.py --docs docs/results.md --snippet search_view \
  --row "$(row "v2 + 81,920, the plain expert" film_continue_v2)" --row "$(row "v2 + 81,920, searching expert, view rule" film_search_view)"
