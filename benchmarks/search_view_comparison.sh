#!/bin/bash
# Issue 22's searching expert with the view rule, at a fixed budget from film_grounded_64_v2.pt: 81,920 DAgger
# frames each, same seed, with the plain expert (configs/il/grounded/film_continue_v2.yaml), the view-rule
# searching expert (film_search_view.yaml, env.search_view_yaw=60) and the same with the goal also counted seen
# within 1 m (film_search_view_near.yaml, env.search_seen_within=1); then that arm trained on for 245,760 more
# frames from its committed snapshot (film_search_view_near_continue.yaml), then paired against v2 over three
# seeds (benchmarks/paired_comparison.py). Each is measured on the 100 val easy +
# medium episodes by rfsg diagnose (greedy; traces kept gzipped in docs/data/diagnose/, the table written by
# benchmarks/diagnose_docs.sh) and by rfsg eval with sampled moves, seeds 101 and 1 (and 2 for the trained-on arm; per-episode files in
# docs/data/stop_threshold/, the tables in docs/results.md, stop_threshold:search_view_*). Resumable: a
# finished step is skipped, a killed one resumes. About 45 minutes an arm on 2 vCPUs alone, the last about 100.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
RFSG=${RFSG:-rfsg}
export PYTHONUNBUFFERED=1
again() { [ -f "$1/ckpt/latest.pt" ] && echo --resume || true; }
# arm:name:updates:seeds of the sampled moves (8 envs x 64 steps = 512 frames an update)
for spec in film_continue_v2:search_view_plain:160:101,1 film_search_view:search_view:160:101,1 \
            film_search_view_near:search_view_near:160:101,1 \
            film_search_view_near_continue:search_view_near_continue:480:101,1,2; do
  IFS=: read -r arm name updates seeds <<< "$spec"
  last=runs/grounded/$arm/ckpt/ckpt.$(printf %07d "$updates").pt
  [ -f $last ] || $RFSG train --config configs/il/grounded/$arm.yaml $(again runs/grounded/$arm)
  for d in easy medium; do
    out=docs/data/diagnose/$name.val_$d.json.gz
    [ -f $out ] && continue
    OMP_NUM_THREADS=1 $RFSG diagnose --checkpoint $last --split val --difficulty $d --probe-episodes 20 --json runs/grounded/diag_$arm.val_$d.json
    gzip -9 -c runs/grounded/diag_$arm.val_$d.json > $out
  done
  OMP_NUM_THREADS=1 $PY benchmarks/stop_threshold.py --checkpoint $last --thresholds 0.5 --moves-seeds $seeds \
    --out docs/data/stop_threshold/$name --docs docs/results.md --snippet search_view_$arm
done
# The trained-on arm against v2, three seeds each, paired over the 100 episodes (v2's seed-2 runs are
# added to its sweep's folder; its table in docs/results.md is stop_threshold:film_v2).
for d in easy medium; do
  where=docs/data/stop_threshold/film_v2/t0.5_moves_s2_$d
  [ -f $where/episodes.csv ] || OMP_NUM_THREADS=1 $RFSG eval --checkpoint rfsg/data/checkpoints/film_grounded_64_v2.pt \
    --split val --difficulty $d --num-envs 1 --sample-moves --seed 2 --out $where model.stop_threshold=0.5
done
S=docs/data/stop_threshold
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "film_grounded_64_v2=$S/film_v2" \
  --b "+ 245,760 more, searching expert=$S/search_view_near_continue" --docs docs/results.md --snippet near_continue
# Every arm against v2 on the two seeds they all have.
$PY benchmarks/paired_comparison.py --seeds 101,1 --a "film_grounded_64_v2=$S/film_v2" \
  --b "plain expert=$S/search_view_plain" --b "view rule=$S/search_view" --b "view rule or within 1 m=$S/search_view_near" \
  --b "the same + 245,760=$S/search_view_near_continue" --docs docs/results.md --snippet search_view_two_seeds
PYTHON=$PY benchmarks/diagnose_docs.sh
