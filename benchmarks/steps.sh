# Sourced by the benchmark scripts from the repository root; each step is skipped when its output exists.
# PYTHON and RFSG name the interpreter and the CLI (default: python, rfsg); $S is where val_moves writes.
# val_moves CHECKPOINT NAME SEEDS DIFFICULTIES [OVERRIDES...]: val runs with greedy STOP at 0.5 and sampled moves,
#   into the folders benchmarks/stop_threshold.py and paired_comparison.py read
#   (docs/data/stop_threshold/NAME/t0.5_moves_sS_D), e.g. val_moves C.pt film 101,1,2 easy,medium.
# val_moves_at THRESHOLD CHECKPOINT NAME SEEDS DIFFICULTIES [OVERRIDES...]: the same at another STOP threshold
#   (NAME/tTHRESHOLD_moves_sS_D); moves_csvs THRESHOLD NAME SEEDS DIFFICULTIES: those runs' CSVs, comma-joined.
# train_to CONFIG RUN_DIR UPDATES: rfsg train until RUN_DIR holds that update's checkpoint (8 envs x 64 steps
#   = 512 frames an update), resuming a killed run.
# ship RUN_CHECKPOINT NAME COMMAND NAMED FLOOR: rfsg snapshot of RUN_CHECKPOINT to rfsg/data/checkpoints/NAME.pt
#   (greedy STOP at 0.5, COMMAND recorded in its card), its val, test and test_unseen runs with sampled moves
#   (docs/data/eval/NAME_moves.SPLIT.json) and its guard (NAMED test-easy episodes, SR floor FLOOR).
# card_table NAME: its val, test and test_unseen rows (docs/data/eval/NAME_moves.SPLIT.json) into its model card.
# split_table SNIPPET LABEL=NAME...: docs/results.md's results_table SNIPPET, for each split the row "LABEL SPLIT" of each
#   agent (docs/data/eval/NAME_moves.SPLIT.json).
# keep_curve RUN_DIR DEST: a training run's metrics.jsonl copied to DEST once (the committed curve is the measured run's).
# retired NAME COMMIT: the path of a retired shipped checkpoint, restored from git into runs/retired/ when missing.
# diagnose_kept OUT.json.gz CHECKPOINT DIFFICULTY [ARGS...]: rfsg diagnose on val DIFFICULTY (seed 101, ARGS added),
#   its --json traces gzipped into OUT, skipped when OUT exists.
# diagnose_moves CHECKPOINT NAME: rfsg diagnose with sampled moves (seed 101, 20 probe episodes) on val easy and
#   medium, into docs/data/diagnose/NAME.val_D.json.gz.
# graph_check CHECKPOINT NAME FP32_FOLDER SNIPPET: what the scene graph does in a shipped agent: its val runs (seed
#   101, easy and medium) intact and with F_env zeroed, paired with its fp32 training checkpoint's (FP32_FOLDER) into
#   docs/results.md's SNIPPET, F_env's share of the compression (graph_effect.py), and its diagnose rows.
PY=${PYTHON:-python}
RFSG=${RFSG:-rfsg}
S=docs/data/stop_threshold
export PYTHONUNBUFFERED=1
val_moves() { val_moves_at 0.5 "$@"; }
val_moves_at() {
  local t=$1 ck=$2 name=$3 seeds=$4 diffs=$5; shift 5
  for s in ${seeds//,/ }; do for d in ${diffs//,/ }; do
    local w=$S/$name/t${t}_moves_s${s}_$d
    [ -f $w/episodes.csv ] || OMP_NUM_THREADS=1 $RFSG eval --checkpoint $ck --split val --difficulty $d --num-envs 1 \
      --sample-moves --seed $s --out $w model.stop_threshold=$t "$@"
  done; done
}
moves_csvs() {
  local t=$1 name=$2 seeds=$3 diffs=$4 out=()
  for s in ${seeds//,/ }; do for d in ${diffs//,/ }; do out+=($S/$name/t${t}_moves_s${s}_$d/episodes.csv); done; done
  (IFS=,; echo "${out[*]}")
}
train_to() {
  [ -f $2/ckpt/ckpt.$(printf %07d "$3").pt ] && return
  local again; again=$([ -f $2/ckpt/latest.pt ] && echo --resume || true)
  OMP_NUM_THREADS=1 $RFSG train --config $1 train.total_frames=$(($3 * 512)) $again
}
ship() {
  local src=$1 n=$2 command=$3 named=$4 floor=$5 c=rfsg/data/checkpoints/$2.pt e=docs/data/eval
  [ -f $c ] || $RFSG snapshot $src --out $c --set model.stop_threshold=0.5 --command "$command"
  for s in val test test_unseen; do
    [ -f $e/${n}_moves.$s.json ] || OMP_NUM_THREADS=1 $RFSG eval --checkpoint $c --split $s --num-envs 1 --sample-moves \
      --out runs/ship/$n/$s --json $e/${n}_moves.$s.json
  done
  [ -f ${c%.pt}.guard.json ] || OMP_NUM_THREADS=1 $PY benchmarks/checkpoint_guard.py $c --sets test_easy --candidates 50 \
    --named $named --floor $floor --write
}
diagnose_kept() {
  local out=$1 ck=$2 d=$3 raw; shift 3
  [ -f $out ] && return
  raw=runs/diagnose/$(basename ${out%.json.gz}).json
  mkdir -p runs/diagnose
  OMP_NUM_THREADS=1 $RFSG diagnose --checkpoint $ck --split val --difficulty $d --seed 101 --json $raw "$@"
  gzip -9 -c $raw > $out
}
diagnose_moves() {
  for d in easy medium; do
    diagnose_kept docs/data/diagnose/$2.val_$d.json.gz $1 $d --probe-episodes 20 --sample-moves
  done
}
retired() {
  local out=runs/retired/$1.pt
  [ -f $out ] || { mkdir -p runs/retired && git show $2:rfsg/data/checkpoints/$1.pt > $out; }
  echo $out
}
card_table() {
  local e=docs/data/eval/$1_moves
  $PY benchmarks/results_table.py --row "val=$e.val.json" --row "test=$e.test.json" --row "test_unseen=$e.test_unseen.json" \
    --docs rfsg/data/checkpoints/$1.md --snippet moves
}
split_table() {
  local snippet=$1 rows=() s a; shift
  for s in val test test_unseen; do for a in "$@"; do rows+=(--row "${a%=*} $s=docs/data/eval/${a##*=}_moves.$s.json"); done; done
  $PY benchmarks/results_table.py --docs docs/results.md --snippet $snippet "${rows[@]}"
}
keep_curve() {
  [ -f $2/metrics.jsonl ] || { mkdir -p $2 && cp $1/metrics.jsonl $2/; }
}
graph_check() {
  local c=$1 n=$2
  val_moves $c $n 101 easy,medium
  val_moves $c ${n}_graph_zero 101 easy,medium model.graph_zero=true
  $PY benchmarks/paired_comparison.py --seeds 101 --a "$n=$S/$n" --b "the same, scene graph zeroed=$S/${n}_graph_zero" \
    --b "the fp32 training checkpoint=$3" --docs docs/results.md --snippet $4
  [ -f docs/data/graph_effect_$n.json ] || OMP_NUM_THREADS=1 $PY benchmarks/graph_effect.py --checkpoint $c --split val \
    --difficulty easy --num-envs 1 --json docs/data/graph_effect_$n.json
  diagnose_moves $c ${n}_moves
  PYTHON=$PY benchmarks/diagnose_docs.sh
}
