#!/bin/bash
# Issue 23, session 19: the RFSG PPO run's best val checkpoint (1,500 updates, committed as
# wip/rfsg_fusion_ppo_wip.pt) carried on for 400 updates with the learning rate decayed linearly to 0
# (configs/ppo/rfsg_lr_decay.yaml), where the constant-rate run's single checkpoints oscillated on val; and the
# same with the encoder's rate at a tenth (rfsg_lr_decay_encoder01.yaml, ppo.encoder_lr_scale), where PPO cost
# the STOP switch discrimination. Each checkpoint is measured on the 100 val easy + medium episodes with greedy
# STOP at 0.5 and sampled moves over three seeds, paired (benchmarks/paired_comparison.py) against the
# checkpoint both go on from. Needs benchmarks/ppo_longer.sh's val runs of the 1,500-update checkpoint and of
# FiLM. Resumable: a finished step is skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
source benchmarks/steps.sh
for spec in rfsg_lr_decay:200,400 rfsg_lr_decay_encoder01:400; do  # ARM:CHECKPOINTS MEASURED
  arm=${spec%%:*} updates=${spec#*:}
  train_to configs/ppo/$arm.yaml runs/ppo/$arm 400
  for k in ${updates//,/ }; do
    val_moves runs/ppo/$arm/ckpt/ckpt.$(printf %07d $k).pt ${arm}_c$k 101,1,2 easy,medium
  done
  keep_curve runs/ppo/$arm docs/data/ppo/$arm
done
B=()
for k in 200 400; do B+=(--b "+ $k updates, rate decayed to 0 over 400=$S/rfsg_lr_decay_c$k"); done
B+=(--b "+ 400 updates, the same, encoder at 0.1 of it=$S/rfsg_lr_decay_encoder01_c400")
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "1,500 updates at the constant rate (the start)=$S/rfsg_fusion_ppo_c1500" \
  "${B[@]}" --b "FiLM film_ppo_64_v1 (2,000 updates, fp32)=$S/ppo_film_v2_c2000" --docs docs/results.md --snippet rfsg_lr_decay
$PY benchmarks/paired_comparison.py --seeds 101,1,2 --a "rate decayed, 400 updates=$S/rfsg_lr_decay_c400" \
  --b "the same, encoder at 0.1 of it=$S/rfsg_lr_decay_encoder01_c400" --docs docs/results.md --snippet rfsg_encoder01
$PY benchmarks/train_curve.py --run "rate decayed=docs/data/ppo/rfsg_lr_decay" \
  --run "rate decayed, encoder at 0.1=docs/data/ppo/rfsg_lr_decay_encoder01" --block 100 \
  --docs docs/results.md --snippet rfsg_lr_decay_curve
# The decayed run's last checkpoint against the shipped rfsg_ppo_64_v1 (its run's 350-update checkpoint), on the
# first three seeds and then on five (seeds 3 and 4 run for both after the three-seed comparison)
val_moves runs/ppo/rfsg_lr_decay/ckpt/ckpt.0000400.pt rfsg_lr_decay_c400 3,4 easy,medium
val_moves runs/ppo/rfsg_fusion_film/ckpt/ckpt.0000350.pt rfsg_fusion_ppo_c350 3,4 easy,medium
for seeds in 101,1,2 101,1,2,3,4; do
  $PY benchmarks/paired_comparison.py --seeds $seeds --a "rfsg_ppo_64_v1 (350 updates, fp32)=$S/rfsg_fusion_ppo_c350" \
    --b "1,500 + 400 updates, rate decayed=$S/rfsg_lr_decay_c400" --docs docs/results.md --snippet rfsg_v2_seeds_${seeds//,/_}
done
# Shipped (beyond noise on val over five seeds) as rfsg_ppo_64_v2 and measured once on val, test and test_unseen
# (`ship runs/ppo/rfsg_lr_decay/ckpt/ckpt.0000400.pt rfsg_ppo_64_v2 "rfsg pretrain --config
# configs/pretrain/rfsg_fusion_from_film.yaml && rfsg train --config configs/ppo/rfsg_fusion_film.yaml
# train.total_frames=768000 && rfsg snapshot runs/ppo/rfsg_fusion_film/ckpt/ckpt.0001500.pt --out
# rfsg/data/checkpoints/wip/rfsg_fusion_ppo_wip.pt --set model.stop_threshold=0.5 && rfsg train --config
# configs/ppo/rfsg_lr_decay.yaml" 10 0.7`, then card_table); retired in session 21 by rfsg_ppo_64_v3
# (benchmarks/rfsg_stop_label_near.sh), so the steps below read it from git.
N=rfsg_ppo_64_v2; C=$(retired $N ca882db)
split_table rfsg_ppo_v2 rfsg_ppo_64_v1=rfsg_ppo_64_v1 $N=$N film_ppo_64_v1=film_ppo_64_v1
# The fp16 file against its fp32 training checkpoint, and what the scene graph does in it (F_env zeroed on the
# same episodes and seed; F_env's share of the compression)
graph_check $C $N $S/rfsg_lr_decay_c400 rfsg_ppo_v2_graph
# Its STOP threshold: 0.65 against the shipped 0.5 on the same three seeds (the fp32 checkpoint)
val_moves_at 0.65 runs/ppo/rfsg_lr_decay/ckpt/ckpt.0000400.pt rfsg_lr_decay_c400 101,1,2 easy,medium
$PY benchmarks/paired_comparison.py --a "STOP threshold 0.5 (shipped)=$(moves_csvs 0.5 rfsg_lr_decay_c400 101,1,2 easy,medium)" \
  --b "0.65=$(moves_csvs 0.65 rfsg_lr_decay_c400 101,1,2 easy,medium)" \
  --docs docs/results.md --snippet rfsg_v2_threshold
