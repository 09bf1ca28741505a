#!/usr/bin/env bash
# docs/scenarios.md: how much over-voltage MPPT causes on the Iowa feeder, for k in {2,4,6},
# delta in {0.03,0.05} and both scenario modes (200 random hours each, no control), the
# no-PV base, and the baselines at the defaults. Writes $OUT/no_control.csv and
# $OUT/baselines.csv.
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/scenarios}
EPISODES=${EPISODES:-200}
mkdir -p "$OUT"
field() { json_field "$@"; }
hours_violating() {  # share of episodes (hours) with a violation, from episodes.csv
  awk -F, 'NR > 1 { n++; if ($4 > 0) v++ } END { printf "%.4f", v / n }' "$1/episodes.csv"
}
echo "scenario,delta,k,violation_fraction,hours_with_violation,v_min_pu,v_max_pu" > "$OUT/no_control.csv.tmp"
for mode in paper solar; do for delta in 0.03 0.05; do for k in 2 4 6 1e-6; do
  dir=$OUT/none-$mode-$delta-$k
  j=$("$GRIDRL" -q evaluate "${FEEDER[@]}" --controller none --episodes "$EPISODES" \
      --episode-steps 2 --seed 1 --scenario "$mode" --delta "$delta" --pv-scale "$k" \
      --json --out "$dir" | tail -n 1)
  echo "$mode,$delta,$k,$(field "$j" violation_fraction),$(hours_violating "$dir"),$(field "$j" v_min_pu),$(field "$j" v_max_pu)" >> "$OUT/no_control.csv.tmp"
done; done; done
mv "$OUT/no_control.csv.tmp" "$OUT/no_control.csv"
echo "controller,mean_episode_reward,violation_fraction,final_violation_fraction,v_max_pu,mean_p_over_penv,mean_q_over_s" > "$OUT/baselines.csv.tmp"
for c in none voltvar voltvar-integral voltwatt voltvar-voltwatt; do
  j=$("$GRIDRL" -q evaluate "${FEEDER[@]}" --controller "$c" --episodes 100 --seed 1 --json | tail -n 1)
  echo "$c,$(field "$j" mean_episode_reward),$(field "$j" violation_fraction),$(field "$j" final_violation_fraction),$(field "$j" v_max_pu),$(field "$j" mean_p_over_penv),$(field "$j" mean_q_over_s)" >> "$OUT/baselines.csv.tmp"
done
mv "$OUT/baselines.csv.tmp" "$OUT/baselines.csv"
echo "wrote $OUT/no_control.csv and $OUT/baselines.csv"
