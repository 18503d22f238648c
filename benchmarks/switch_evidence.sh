#!/usr/bin/env bash
# docs/results.md, "What the STOP switch lacks" (session 23): STOP rules over time replayed exactly on the
# committed val traces of rfsg_ppo_64_v3 and film_ppo_64_v1 (seed 101, sampled moves), and readouts of v3's
# GRU state and fused maps, fitted on its training-split walks (recorded once into runs/switch_readouts,
# about 15 min on 2 cores) and scored on its val easy + medium runs.
# usage: bash benchmarks/switch_evidence.sh   (PYTHON names the interpreter)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
D=docs/data/diagnose
$PY benchmarks/stop_rules.py --docs docs/results.md --snippet rfsg_v3 \
  --agent "rfsg_ppo_64_v3=$D/rfsg_ppo_64_v3_search.val_easy.json.gz,$D/rfsg_ppo_64_v3_search.val_medium.json.gz" \
  --agent "film_ppo_64_v1=$D/film_ppo_64_v1_search.val_easy.json.gz,$D/film_ppo_64_v1_search.val_medium.json.gz"
OMP_NUM_THREADS=1 $PY benchmarks/switch_readouts.py --checkpoint rfsg/data/checkpoints/rfsg_ppo_64_v3.pt \
  --docs docs/results.md --snippet rfsg_v3
