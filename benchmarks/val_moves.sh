# Sourced by the benchmark scripts: val runs with greedy STOP at 0.5 and sampled moves, into the folder names
# that benchmarks/stop_threshold.py and paired_comparison.py read (docs/data/stop_threshold/NAME/t0.5_moves_sS_D).
# val_moves CHECKPOINT NAME SEEDS DIFFICULTIES [OVERRIDES...], e.g. val_moves C.pt film 101,1,2 easy,medium;
# a run whose per-episode CSV exists is skipped. Needs $RFSG.
val_moves() {
  local ck=$1 name=$2 seeds=$3 diffs=$4; shift 4
  for s in ${seeds//,/ }; do for d in ${diffs//,/ }; do
    local w=docs/data/stop_threshold/$name/t0.5_moves_s${s}_$d
    [ -f $w/episodes.csv ] || OMP_NUM_THREADS=1 $RFSG eval --checkpoint $ck --split val --difficulty $d --num-envs 1 \
      --sample-moves --seed $s --out $w model.stop_threshold=0.5 "$@"
  done; done
}
