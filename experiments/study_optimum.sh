#!/usr/bin/env bash
# How far from the optimum (docs/studies.md, docs/oracle.md): every controller against the
# oracle on the same test episodes, over inverter sizings R in {1.0, 1.02, 1.05, 1.11} x k in
# {2, 4, 6} on Iowa 240: MPPT, integral Volt-VAR, Volt-VAR + Volt-Watt (both priorities), the
# learned joint P/Q policy and the learned Q-only policy (the default method, one seed), the
# Q-only oracle and the oracle. Writes $OUT/sensitivity.csv (one row per case and controller,
# with inverter_ratio, optimality_gap and energy_vs_oracle) and its figures (gridrl report).
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/study_optimum}
ITERATIONS=${ITERATIONS:-30}
EPISODES=${EPISODES:-10}
RATIOS=${RATIOS:-1.0 1.02 1.05 1.11}
KS=${KS:-2 4 6}
MODE=${MODE:-paper}
DELTA=${DELTA:-0.03}
mkdir -p "$OUT"
cases=()
for r in $RATIOS; do for k in $KS; do cases+=("$r:$k"); done; done
for c in "${cases[@]}"; do
  r=${c%:*} k=${c#*:}
  dir=$OUT/R$r-k$k
  settings=(--scenario "$MODE" --delta "$DELTA" --pv-scale "$k" --inverter-ratio "$r")
  launch train_run "$dir/joint" "${FEEDER[@]}" "${TRAIN_EXTRA[@]}" "${settings[@]}" \
    --iterations "$ITERATIONS" --seed 1 --quiet
  launch train_run "$dir/q_only" "${FEEDER[@]}" "${TRAIN_EXTRA[@]}" "${settings[@]}" --q-only \
    --iterations "$ITERATIONS" --seed 1 --quiet
done
wait
CSV=$OUT/sensitivity.csv
echo "$SENSITIVITY_HEADER,inverter_ratio,optimality_gap,energy_vs_oracle" > "$CSV.tmp"
for c in "${cases[@]}"; do
  r=${c%:*} k=${c#*:}
  dir=$OUT/R$r-k$k
  echo "== R=$r k=$k"
  "$GRIDRL" -q compare "${FEEDER[@]}" --scenario "$MODE" --delta "$DELTA" --pv-scale "$k" \
    --inverter-ratio "$r" --hours test --episodes "$EPISODES" --seed 100000 --out "$dir" \
    --controllers "none,voltvar-integral,voltvar-voltwatt,voltvar-voltwatt/active,policy:$dir/joint,policy:$dir/q_only,oracle/q-only,oracle"
  # compare.csv: controller,mean_episode_reward,optimality_gap,violation_fraction,
  # curtailment_fraction,energy_vs_oracle,mean_q_over_s,v_min_pu,v_max_pu,powerflow_failures
  tail -n +2 "$dir/compare.csv" | while IFS=, read -r name reward gap viol curt energy q vmin vmax _; do
    case $name in policy:*/joint) name=joint ;; policy:*/q_only) name=q_only ;; esac
    echo "$MODE,$DELTA,$k,$name,$reward,$viol,,$vmax,,$curt,$q,$MODEL,$r,$gap,$energy"
  done >> "$CSV.tmp"
done
mv "$CSV.tmp" "$CSV"
"$GRIDRL" report "$OUT"
echo "wrote $CSV; figures in $OUT/figures"
