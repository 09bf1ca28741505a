#!/usr/bin/env bash
# Does joint P/Q pay? The decentralized policy restricted to Q (P held at MPPT) against the
# joint one, over k in {2,4,6}, delta in {0.03,0.05} and both scenario modes; integral
# Volt-VAR and MPPT as references. Writes $OUT/sensitivity.csv (one row per case and
# controller: reward, violations, curtailment, reactive power, the feeder script) and its two
# bar charts.
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/study_joint_vs_q}
ITERATIONS=${ITERATIONS:-15}
EPISODES=${EPISODES:-50}
AGENTS=${AGENTS:-all}
KS=${KS:-2 4 6}
DELTAS=${DELTAS:-0.03 0.05}
MODES=${MODES:-paper solar}
mkdir -p "$OUT"
CSV=$OUT/sensitivity.csv
echo "$SENSITIVITY_HEADER" > "$CSV.tmp"
for mode in $MODES; do for delta in $DELTAS; do for k in $KS; do
  case_dir=$OUT/$mode-d$delta-k$k
  settings=(--agents "$AGENTS" --scenario "$mode" --delta "$delta" --pv-scale "$k")
  echo "== $mode delta=$delta k=$k"
  train_run "$case_dir/joint" "${FEEDER[@]}" "${TRAIN_EXTRA[@]}" "${settings[@]}" \
    --policy decentralized --reward global --iterations "$ITERATIONS" --seed 1 --quiet
  train_run "$case_dir/q_only" "${FEEDER[@]}" "${TRAIN_EXTRA[@]}" "${settings[@]}" --q-only \
    --policy decentralized --reward global --iterations "$ITERATIONS" --seed 1 --quiet
  for c in none voltvar-integral "policy:$case_dir/joint" "policy:$case_dir/q_only"; do
    name=${c##*/}
    extra=()
    [ "$name" = q_only ] && extra=(--q-only)
    j=$("$GRIDRL" -q evaluate "${FEEDER[@]}" "${settings[@]}" "${extra[@]}" --controller "$c" \
        --episodes "$EPISODES" --seed 100000 --hours test --json | tail -n 1)
    sensitivity_row "$mode" "$delta" "$k" "$name" "$j" >> "$CSV.tmp"
  done
done; done; done
mv "$CSV.tmp" "$CSV"
"$GRIDRL" report "$OUT"
echo "wrote $CSV; figures in $OUT/figures"
