#!/usr/bin/env bash
# Which learning method: actor (the paper's MLP or the dead-band actor) x credit assignment
# (global reward, per-agent reward, per-agent plus neighbours), each trained ITERATIONS on
# training hours and judged on the same test-hour episodes, on a few cases of the grid.
# Writes $OUT/methods.csv (one row per case and method). Re-running resumes.
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/study_credit}
ITERATIONS=${ITERATIONS:-100}
EPISODES=${EPISODES:-50}
CASES=${CASES:-"paper:0.03:2 paper:0.03:6 solar:0.03:6"}
JOBS=${JOBS:-2}
# name = train options
METHODS=(
  "deadband-global=--policy deadband --reward global"
  "deadband-local=--policy deadband --reward local"
  "deadband-local-nb0.5=--policy deadband --reward local --neighbor-weight 0.5"
  "mlp-global=--policy decentralized --reward global --init-log-std -1"
  "mlp-local=--policy decentralized --reward local --init-log-std -1"
)
mkdir -p "$OUT"

run() {  # case method
  local mode delta k
  IFS=: read -r mode delta k <<< "$1"
  local name=${2%%=*} options
  read -r -a options <<< "${2#*=}"
  local dir=$OUT/$mode-d$delta-k$k/$name
  local settings=(--agents all --scenario "$mode" --delta "$delta" --pv-scale "$k")
  train_run "$dir/train" "${FEEDER[@]}" "${settings[@]}" "${options[@]}" \
    --iterations "$ITERATIONS" --seed 1 --quiet
  local j key line="$mode,$delta,$k,$name"
  j=$("$GRIDRL" -q evaluate "${FEEDER[@]}" "${settings[@]}" --controller "policy:$dir/train" \
    --episodes "$EPISODES" --seed 100000 --hours test --out "$dir/eval" --json | tail -n 1)
  for key in mean_episode_reward violation_fraction final_violation_fraction \
      curtailment_fraction mean_q_over_s; do
    line="$line,$(json_field "$j" "$key")"
  done
  echo "$line" > "$dir/row.csv"
  echo "done: $1 $name"
}

for c in $CASES; do for m in "${METHODS[@]}"; do launch run "$c" "$m"; done; done
wait
{ echo "scenario,delta,k,method,mean_episode_reward,violation_fraction,final_violation_fraction,curtailment_fraction,mean_q_over_s"
  for c in $CASES; do
    IFS=: read -r mode delta k <<< "$c"
    for m in "${METHODS[@]}"; do cat "$OUT/$mode-d$delta-k$k/${m%%=*}/row.csv"; done
  done; } > "$OUT/methods.csv"
echo "wrote $OUT/methods.csv"
