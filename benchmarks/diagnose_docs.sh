#!/bin/bash
# Regenerates every rfsg diagnose block of the docs from the traces kept in docs/data/diagnose/
# (benchmarks/diagnose_table.py pools each agent's val easy + medium files), so that the tables and the
# README verdicts cannot drift from the traces or from each other.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python}
d() { echo "$1=docs/data/diagnose/$2.val_easy.json.gz,docs/data/diagnose/$2.val_medium.json.gz"; }
$PY benchmarks/diagnose_table.py --docs docs/results.md --snippet grounded \
  --row "$(d "FiLM snapshot (0 frames, the start)" snapshot)" \
  --row "$(d "today + 40,960" today)" \
  --row "$(d "+ visible STOP + 40,960" visible_stop)" \
  --row "$(d "+ stop switch + 40,960" stop_switch)" \
  --row "$(d "+ searching expert + 40,960" search)" \
  --row "$(d "+ stop switch, critic kept + 40,960" stop_switch_critic)" \
  --row "$(d "+ shared-view pretraining (switch, critic kept) + 40,960" shared_view)" \
  --row "$(d "the same, trained on to 368,640 (shipped film_grounded_64_v1)" film_grounded_64_v1)" \
  --row "$(d "and on for 430,080 more (shipped film_grounded_64_v2)" film_grounded_64_v2)" \
  --row "$(d "RFSG by the same recipe, 368,640, threshold 0.5" rfsg_grounded_64_v1_t0.5)" \
  --row "$(d "the same at its val-tuned threshold 0.15 (shipped rfsg_grounded_64_v1)" rfsg_grounded_64_v1)" \
  --row "$(d "RFSG trained on to 614,400 frames, threshold 0.15 (not shipped)" rfsg_grounded_614k)" >/dev/null
$PY benchmarks/diagnose_table.py --docs docs/results.md --snippet search_view \
  --row "$(d "film_grounded_64_v2 (the start)" film_grounded_64_v2)" \
  --row "$(d "v2 + 81,920, the plain expert" search_view_plain)" \
  --row "$(d "v2 + 81,920, searching expert, view rule" search_view)" \
  --row "$(d "v2 + 81,920, searching expert, view rule or within 1 m" search_view_near)" \
  --row "$(d "the same trained on for 245,760 more" search_view_near_continue)" >/dev/null
$PY benchmarks/diagnose_table.py --docs docs/results.md --snippet ppo \
  --row "$(d "film_grounded_64_v2 (the start), greedy STOP + sampled moves (seed 101)" film_grounded_64_v2_moves)" \
  --row "$(d "film_ppo_64_v1 (PPO, 1,024,000 frames), greedy STOP + sampled moves (seed 101)" film_ppo_64_v1_moves)" \
  --row "$(d "rfsg_ppo_64_v1 (fusions fitted to film_ppo_64_v1, then PPO, 179,200 frames), the same (seed 101)" rfsg_ppo_64_v1_moves)" \
  --row "$(d "rfsg_ppo_64_v2 (the same run to 1,500 updates, then 400 with the rate decayed, 972,800 frames), the same (seed 101)" rfsg_ppo_64_v2_moves)" \
  --row "$(d "rfsg_ppo_64_v3 (the same, its last 400 updates with the STOP label within 0.5 m), the same (seed 101)" rfsg_ppo_64_v3_moves)" >/dev/null
$PY benchmarks/diagnose_table.py --docs README.md --snippet readme --verdicts \
  --row "$(d "FiLM film_ppo_64_v1 (val easy + medium, greedy STOP + sampled moves)" film_ppo_64_v1_moves)" \
  --row "$(d "FiLM film_grounded_64_v2 (val easy + medium, greedy)" film_grounded_64_v2)" \
  --row "$(d "RFSG rfsg_ppo_64_v3 (val easy + medium, greedy STOP + sampled moves)" rfsg_ppo_64_v3_moves)" \
  --row "$(d "FiLM film_pt_il_64_v1 (val easy + medium, greedy)" snapshot)"
