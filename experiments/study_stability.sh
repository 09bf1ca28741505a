#!/usr/bin/env bash
# docs/studies.md, "Where local rules fail": feeders and settings where the IEEE 1547 rules do
# worse than doing nothing or leave most violations, every controller against the oracle on the
# same test episodes, with the stability certificate. Per case: the default method and the
# paper's method (--policy decentralized --reward global) trained on training hours, then
# `gridrl compare` of MPPT, every rule (voltvar-stable included), both policies and the oracle.
# Writes $OUT/sensitivity.csv (one row per case and controller, with optimality_gap and the
# certificate's worst radius) and the figures of `gridrl report` ($OUT/figures:
# sensitivity_gap, sensitivity_violations, sensitivity_curtailment).
#   CASES       which cases (default: lv iowa-tight ieee123 ieee34; also 8500-paper 8500-solar)
#   ITERATIONS  the default method's PPO iterations (100); PAPER_ITERATIONS the paper's (30)
#   EPISODES    test episodes per case (20, from seed 1)
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/study_stability}
CASES=${CASES:-lv iowa-tight ieee123 ieee34}
ITERATIONS=${ITERATIONS:-100}
PAPER_ITERATIONS=${PAPER_ITERATIONS:-30}
EPISODES=${EPISODES:-20}
FEEDERS=$ROOT/../shared/feeders
mkdir -p "$OUT"

# case_settings NAME: the feeder and problem options of a case, one per line.
case_settings() {
  case $1 in
    lv) printf '%s\n' --model "$ROOT/experiments/lv_vsource_1pu.dss" --loads shapes \
          --scenario solar --pv-scale 4 --delta 0.03 ;;
    iowa-tight) printf '%s\n' "${FEEDER[@]}" --scenario solar --inverter-ratio 1.0 \
          --pv-scale 6 --delta 0.01 ;;
    ieee123) printf '%s\n' --model "$FEEDERS/123Bus/IEEE123Master.dss" \
          --load-profiles "iowa:$LOADS" --scenario solar --pv-scale 8 --delta 0.03 ;;
    ieee34) printf '%s\n' --model "$FEEDERS/34Bus/ieee34Mod1.dss" \
          --load-profiles "iowa:$LOADS" --scenario solar --pv-scale 4 --delta 0.03 ;;
    8500-paper|8500-solar) printf '%s\n' --model "$FEEDERS/8500-Node/Master.dss" --agents all \
          --scenario "${1#8500-}" --delta 0.03 ;;
    *) echo "unknown case $1 (lv, iowa-tight, ieee123, ieee34, 8500-paper, 8500-solar)" >&2
       return 2 ;;
  esac
}

CSV=$OUT/sensitivity.csv
echo "scenario,delta,k,controller,mean_episode_reward,optimality_gap,violation_fraction,curtailment_fraction,v_min_pu,v_max_pu,loop_spectral_radius_worst,train_s" > "$CSV.tmp"
for name in $CASES; do
  mapfile -t settings < <(case_settings "$name")
  dir=$OUT/$name
  mkdir -p "$dir"
  delta=0.03 k=2
  for ((i = 0; i < ${#settings[@]}; ++i)); do
    case ${settings[i]} in --delta) delta=${settings[i + 1]} ;; --pv-scale) k=${settings[i + 1]} ;; esac
  done
  echo "== $name"
  start=$(date +%s)
  train_run "$dir/default" "${settings[@]}" "${TRAIN_EXTRA[@]}" --hours train \
    --iterations "$ITERATIONS" --seed 1 --quiet
  train_s=$(( $(date +%s) - start ))
  train_run "$dir/paper" "${settings[@]}" --hours train --policy decentralized --reward global \
    --iterations "$PAPER_ITERATIONS" --seed 1 --quiet
  "$GRIDRL" -q compare "${settings[@]}" --hours test --episodes "$EPISODES" --seed 1 \
    --out "$dir/compare" --controllers "none,voltvar,voltvar-integral,voltvar-stable,voltwatt,voltvar-voltwatt,policy:$dir/paper,policy:$dir/default,oracle"
  # compare.csv: controller,mean_episode_reward,optimality_gap,violation_fraction,
  # curtailment_fraction,energy_vs_oracle,mean_q_over_s,v_min_pu,v_max_pu,powerflow_failures,
  # loop_spectral_radius_worst,loop_spectral_radius_median
  tail -n +2 "$dir/compare/compare.csv" |
    while IFS=, read -r c reward gap viol curt _ _ vmin vmax _ rho _; do
      t=
      case $c in policy:*/default) c=default t=$train_s ;; policy:*/paper) c=paper ;; esac
      echo "$name,$delta,$k,$c,$reward,$gap,$viol,$curt,$vmin,$vmax,$rho,$t"
    done >> "$CSV.tmp"
done
mv "$CSV.tmp" "$CSV"
"$GRIDRL" report "$OUT"
echo "wrote $CSV; figures in $OUT/figures"
