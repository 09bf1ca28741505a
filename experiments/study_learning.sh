#!/usr/bin/env bash
# Learned control against today's rules, judged on hours it never trained on: over the grid
# scenario mode x delta x k, the default learning method (`gridrl train` with no method
# options) beside the paper's (decentralized 2-4-4-2 MLPs on the global reward), MPPT and
# integral Volt-VAR, every controller on the same test-hour episodes. Writes
#   $OUT/sensitivity.csv  one row per case and controller (the joint-vs-Q study's columns)
#   $OUT/drift.csv        the default policy's violations with 100- and 1000-step episodes
#   $OUT/seeds.csv        the default method with several seeds on the first case
# and the report's bar charts, and for the first case the voltage profiles and P/p_env
# histogram of every controller ($OUT/<case>/compare/figures). Re-running resumes finished or
# interrupted training runs (to ITERATIONS) and re-evaluates; JOBS cases run side by side.
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/study_learning}
ITERATIONS=${ITERATIONS:-150}        # default method
PAPER_ITERATIONS=${PAPER_ITERATIONS:-$ITERATIONS}
EPISODES=${EPISODES:-50}
MODES=${MODES:-paper solar}
DELTAS=${DELTAS:-0.03 0.05}
KS=${KS:-2 4 6}
SEEDS=${SEEDS:-1 2 3}               # for the first case (mode, delta, k of the lists' heads)
JOBS=${JOBS:-2}
PAPER=${PAPER:-1}                    # 0: skip the paper's method
mkdir -p "$OUT"
train() {  # dir iterations args...: train, or resume what a previous run left
  local dir=$1 iterations=$2
  shift 2
  train_run "$dir" "${FEEDER[@]}" "$@" --iterations "$iterations" --quiet
}

evaluate() {  # out_dir controller settings...: writes out_dir/ and its one-line JSON out_dir.json
  local out=$1 controller=$2
  shift 2
  "$GRIDRL" -q evaluate "${FEEDER[@]}" "$@" --controller "$controller" --episodes "$EPISODES" \
    --seed 100000 --hours test --out "$out" --json | tail -n 1 > "$out.json"
}

run_case() {  # mode delta k
  local mode=$1 delta=$2 k=$3
  local dir=$OUT/$mode-d$delta-k$k
  local settings=(--agents all --scenario "$mode" --delta "$delta" --pv-scale "$k")
  mkdir -p "$dir"
  train "$dir/default" "$ITERATIONS" "${TRAIN_EXTRA[@]}" "${settings[@]}" --seed 1
  [ "$PAPER" = 1 ] && train "$dir/paper" "$PAPER_ITERATIONS" "${settings[@]}" \
    --policy decentralized --reward global --seed 1
  local rows=$dir/rows.csv
  : > "$rows.tmp"
  for c in none voltvar-integral "policy:$dir/default" "policy:$dir/paper"; do
    local name=${c##*/}
    [ "$name" = paper ] && [ "$PAPER" != 1 ] && continue
    [ "$name" = none ] && name=mppt
    evaluate "$dir/eval-$name" "$c" "${settings[@]}"
    sensitivity_row "$mode" "$delta" "$k" "$name" "$(cat "$dir/eval-$name.json")" >> "$rows.tmp"
  done
  # Drift: the same episodes ten times longer.
  evaluate "$dir/eval-default-1000" "policy:$dir/default" "${settings[@]}" --episode-steps 1000
  local a b
  a=$(cat "$dir/eval-default.json")
  b=$(cat "$dir/eval-default-1000.json")
  echo "$mode,$delta,$k,$(json_field "$a" final_violation_fraction),$(json_field "$b" final_violation_fraction),$(json_field "$a" v_min_pu),$(json_field "$b" v_min_pu)" \
    > "$dir/drift.csv"
  mv "$rows.tmp" "$rows"
  echo "done: $mode delta=$delta k=$k"
}

run_seed() {  # seed: the default method on the first case
  local seed=$1 mode delta k
  read -r mode _ <<< "$MODES"; read -r delta _ <<< "$DELTAS"; read -r k _ <<< "$KS"
  local dir=$OUT/seeds/seed$seed
  local settings=(--agents all --scenario "$mode" --delta "$delta" --pv-scale "$k")
  train "$dir/default" "$ITERATIONS" "${TRAIN_EXTRA[@]}" "${settings[@]}" --seed "$seed"
  evaluate "$dir/eval" "policy:$dir/default" "${settings[@]}"
  sensitivity_row "$mode" "$delta" "$k" "default-seed$seed" "$(cat "$dir/eval.json")" > "$dir/row.csv"
  echo "done: seed $seed"
}

for mode in $MODES; do for delta in $DELTAS; do for k in $KS; do
  launch run_case "$mode" "$delta" "$k"
done; done; done
for seed in $SEEDS; do launch run_seed "$seed"; done
wait

{ echo "$SENSITIVITY_HEADER"
  for mode in $MODES; do for delta in $DELTAS; do for k in $KS; do
    cat "$OUT/$mode-d$delta-k$k/rows.csv"
  done; done; done; } > "$OUT/sensitivity.csv.tmp"
mv "$OUT/sensitivity.csv.tmp" "$OUT/sensitivity.csv"
{ echo "scenario,delta,k,final_violation_fraction_100,final_violation_fraction_1000,v_min_pu_100,v_min_pu_1000"
  for mode in $MODES; do for delta in $DELTAS; do for k in $KS; do
    cat "$OUT/$mode-d$delta-k$k/drift.csv"
  done; done; done; } > "$OUT/drift.csv"
{ echo "$SENSITIVITY_HEADER"; for seed in $SEEDS; do cat "$OUT/seeds/seed$seed/row.csv"; done; } > "$OUT/seeds.csv"
"$GRIDRL" report "$OUT" > /dev/null
# The all-agent comparison of the first case: final-step voltage profiles and P/p_env.
read -r mode _ <<< "$MODES"; read -r delta _ <<< "$DELTAS"; read -r k _ <<< "$KS"
first=$OUT/$mode-d$delta-k$k
mkdir -p "$first/compare"
for name in mppt voltvar-integral default paper; do
  [ -d "$first/eval-$name" ] && ln -sfn "../eval-$name" "$first/compare/$name"
done
"$GRIDRL" report "$first/compare" > /dev/null
echo "wrote $OUT/sensitivity.csv, drift.csv, seeds.csv; figures in $OUT/figures"
