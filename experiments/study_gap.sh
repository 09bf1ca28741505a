#!/usr/bin/env bash
# The optimality gap over section 4's grid (docs/studies.md): for each case of
# experiments/study_learning.sh (run it first: this uses its trained policies), MPPT, integral
# Volt-VAR, voltvar-stable, Volt-VAR + Volt-Watt, the default method's policy, the paper's
# method's policy (PAPER=0: not) and the oracle on the same test episodes (gridrl compare). Writes $OUT/gap.csv (one row per case
# and controller: reward, optimality gap, violations, curtailment, energy vs the oracle).
source "$(dirname "$0")/common.sh"
LEARNING=${LEARNING:-$ROOT/out/study_learning}
OUT=${OUT:-$ROOT/out/study_gap}
EPISODES=${EPISODES:-20}
MODES=${MODES:-paper solar}
DELTAS=${DELTAS:-0.03 0.05}
KS=${KS:-2 4 6}
PAPER=${PAPER:-1}                    # 0: study_learning.sh ran with PAPER=0 (no paper's policies)
mkdir -p "$OUT"
csv=$OUT/gap.csv.tmp
echo "scenario,delta,k,controller,mean_episode_reward,optimality_gap,violation_fraction,curtailment_fraction,energy_vs_oracle" > "$csv"
for mode in $MODES; do for delta in $DELTAS; do for k in $KS; do
  case_dir=$LEARNING/$mode-d$delta-k$k
  controllers="none,voltvar-integral,voltvar-stable,voltvar-voltwatt,policy:$case_dir/default"
  [ "$PAPER" = 1 ] && controllers="$controllers,policy:$case_dir/paper"
  for c in ${controllers//,/ }; do
    if [[ $c = policy:* ]] && [ ! -f "${c#policy:}/policy.json" ]; then
      echo "no trained policy in ${c#policy:}: run experiments/study_learning.sh first" >&2
      exit 2
    fi
  done
  echo "== $mode delta=$delta k=$k"
  "$GRIDRL" -q compare "${FEEDER[@]}" --agents all --scenario "$mode" --delta "$delta" \
    --pv-scale "$k" --hours test --episodes "$EPISODES" --seed 100000 --out "$OUT/$mode-d$delta-k$k" \
    --controllers "$controllers,oracle"
  tail -n +2 "$OUT/$mode-d$delta-k$k/compare.csv" |
    while IFS=, read -r name reward gap viol curt energy _; do
      case $name in policy:*/default) name=default ;; policy:*/paper) name=paper ;; esac
      echo "$mode,$delta,$k,$name,$reward,$gap,$viol,$curt,$energy"
    done >> "$csv"
done; done; done
mv "$csv" "$OUT/gap.csv"
echo "wrote $OUT/gap.csv"
