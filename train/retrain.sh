#!/usr/bin/env bash
# Regenerates the interaction data and retrains every committed world model with the committed
# recipe (docs/world-model.md, "Training"), then, with --install, puts the results in place of the
# committed ones and rebuilds what is made from the same data.
#
#   train/retrain.sh DATA RUNS [--seeds "0 1 2"] [--install]
#
# DATA: the dataset folder (`gen --sequences 5000 --seed 0` is run into it unless it already holds
# an index.jsonl). RUNS: one folder per training run (M0 is markers seed 0, I0 the initial model).
# It resumes: a run whose folder already holds its model card is skipped, so a stopped retrain
# goes on where it stopped. Runs go two at a time, one core each, in two lanes that take about
# the same time (about 3 h in all on a 2-core machine for three seeds; 1 h for seed 0 alone).
# Progress: RUNS/done (one line per finished step) and RUNS/<run>/log.
#
# --install, once every run of every seed asked for has finished:
#   1. copies each run's .onnx and .json into static/assets/models/;
#   2. picks the committed evaluation sequences again (eval-subset, 24 per group);
#   3. rebuilds the contact-map database (retrieval-db) and the CMD references
#      (interaction-reference).
# The figures in the docs and in server/tests/eval_world.rs are then rerun by hand
# (`interdreamer eval world-model --data DATA --json`, and with the default data).
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { echo "usage: train/retrain.sh DATA RUNS [--seeds \"0 1 2\"] [--install]" >&2; exit 2; }
[ $# -ge 2 ] || usage
data=$(realpath -m "$1")
runs=$(realpath -m "$2")
shift 2
seeds="0 1 2"
install=0
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) [ $# -ge 2 ] || usage; seeds="$2"; shift 2 ;;
    --install) install=1; shift ;;
    *) usage ;;
  esac
done
for s in $seeds; do
  [[ "$s" =~ ^[0-9]+$ ]] || { echo "retrain: seed '$s' is not a number" >&2; exit 2; }
done

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/interdreamer/target}"
cargo build --release -p interdreamer-train
mkdir -p "$runs"
# A copy of the binary, so that rebuilding the workspace while this runs does not change it.
bin="$runs/interdreamer-train"
cp "$CARGO_TARGET_DIR/release/interdreamer-train" "$bin"
log() { echo "$(date -u +%FT%TZ) $*" | tee -a "$runs/done"; }

if [ ! -f "$data/index.jsonl" ]; then
  t=$(date +%s)
  "$bin" gen --out "$data" --sequences 5000 --seed 0 --threads 2 > "$runs/gen.log" 2>&1
  log "gen: $(( $(date +%s) - t )) s"
fi

recipe=(--epochs 20 --patience 5 --schedule cosine --stride 6 --threads 1)
rollout=(--select-sequences 128 --rollout-sequences 600 --rollout-from-epoch 4)

# run NAME VARIANT MODEL SEED: one training run into $runs/NAME, skipped when done.
run() {
  local name=$1 variant=$2 model=$3 seed=$4 out="$runs/$1"
  if compgen -G "$out/world_*.json" > /dev/null; then
    return 0
  fi
  local extra=("${rollout[@]}")
  [ "$model" = initial ] && extra=()
  [ "$seed" = 0 ] || extra+=(--seed-suffix)
  rm -rf "$out" && mkdir -p "$out"
  local t
  t=$(date +%s)
  if "$bin" world-model --data "$data" --variant "$variant" --model "$model" "${recipe[@]}" \
      --seed "$seed" "${extra[@]}" --out "$out" > "$out/log" 2>&1; then
    log "$name: $(( $(date +%s) - t )) s"
  else
    log "$name: FAILED (see $out/log)"
    return 1
  fi
}

# The lanes, by the times of the last retrain (two at a time, s): markers 2470, contact vertices
# 1850-2020, raw motion 1190, initial 1160, no action 240.
lane_a() {
  run I0 contact_vertices initial 0
  for s in $seeds; do run "M$s" markers rollout "$s"; run "N$s" no_action rollout "$s"; done
}
lane_b() {
  for s in $seeds; do run "C$s" contact_vertices rollout "$s"; run "R$s" raw_motion rollout "$s"; done
}
lane_a & a=$!
lane_b & b=$!
status=0
wait $a || status=1
wait $b || status=1
[ $status = 0 ] || { echo "retrain: a run failed (see $runs/done)" >&2; exit 1; }
log "every run of seeds $seeds finished"

[ $install = 1 ] || exit 0
for s in 0 1 2; do
  for v in C M R N; do
    [ -d "$runs/$v$s" ] || { echo "retrain: --install needs seeds 0 1 2 ($runs/$v$s is missing)" >&2; exit 1; }
  done
done
for dir in "$runs"/[ICMRN][0-9]*; do
  cp "$dir"/world_*.onnx "$dir"/world_*.json static/assets/models/
done
# eval-subset writes only into a folder without sequences: the old picks go (its README stays).
find static/assets/eval/world -mindepth 1 -maxdepth 1 -type d -exec rm -rf {} +
"$bin" eval-subset --data "$data" --out static/assets/eval/world --per-group 24
"$bin" retrieval-db --data "$data"
"$bin" interaction-reference
log "installed: models, eval sequences, contact maps and CMD references"
