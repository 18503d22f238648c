# Sourced by the benchmark scripts (needs $RFSG); each step is skipped when its output exists.
# val_moves CHECKPOINT NAME SEEDS DIFFICULTIES [OVERRIDES...]: val runs with greedy STOP at 0.5 and sampled moves,
#   into the folders benchmarks/stop_threshold.py and paired_comparison.py read
#   (docs/data/stop_threshold/NAME/t0.5_moves_sS_D), e.g. val_moves C.pt film 101,1,2 easy,medium.
# train_to CONFIG RUN_DIR UPDATES: rfsg train until RUN_DIR holds that update's checkpoint (8 envs x 64 steps
#   = 512 frames an update), resuming a killed run.
val_moves() {
  local ck=$1 name=$2 seeds=$3 diffs=$4; shift 4
  for s in ${seeds//,/ }; do for d in ${diffs//,/ }; do
    local w=docs/data/stop_threshold/$name/t0.5_moves_s${s}_$d
    [ -f $w/episodes.csv ] || OMP_NUM_THREADS=1 $RFSG eval --checkpoint $ck --split val --difficulty $d --num-envs 1 \
      --sample-moves --seed $s --out $w model.stop_threshold=0.5 "$@"
  done; done
}
train_to() {
  [ -f $2/ckpt/ckpt.$(printf %07d "$3").pt ] && return
  local again; again=$([ -f $2/ckpt/latest.pt ] && echo --resume || true)
  OMP_NUM_THREADS=1 $RFSG train --config $1 train.total_frames=$(($3 * 512)) $again
}
