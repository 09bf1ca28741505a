#!/usr/bin/env bash
# docs/scenarios.md, "The European LV test case": violation shares of no control and the IEEE
# 1547 baselines on the IEEE European LV feeder with its own 1-minute load shapes
# (--loads shapes), for k in {1,2,4}, delta in {0.03,0.05} and both scenario modes (20
# episodes on test rows each), and the feeder without PV (k = 1e-6, 400 rows of the whole
# day); with the script's source at 1.05 pu and at 1.00 pu (experiments/lv_vsource_1pu.dss).
# Writes $OUT/lv_case.csv.
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/lv_case}
EPISODES=${EPISODES:-20}
mkdir -p "$OUT"
LV=$ROOT/../shared/feeders/LVTestCase/Master.dss
if [ ! -f "$LV" ]; then echo "the European LV case is not at $LV" >&2; exit 2; fi
csv=$OUT/lv_case.csv.tmp
echo "source_pu,scenario,delta,k,controller,violation_fraction,curtailment_fraction,mean_q_over_s,v_min_pu,v_max_pu" > "$csv"
row() {  # source_pu scenario delta k controller json
  echo "$1,$2,$3,$4,$5,$(json_field "$6" violation_fraction),$(json_field "$6" curtailment_fraction),$(json_field "$6" mean_q_over_s),$(json_field "$6" v_min_pu),$(json_field "$6" v_max_pu)" >> "$csv"
}
for source_pu in 1.05 1.00; do
  model=$LV
  [ "$source_pu" = 1.00 ] && model=$ROOT/experiments/lv_vsource_1pu.dss
  for delta in 0.03 0.05; do
    j=$("$GRIDRL" -q evaluate --model "$model" --loads shapes --controller none --episodes 400 \
        --episode-steps 1 --hours all --delta "$delta" --pv-scale 1e-6 --json | tail -n 1)
    row "$source_pu" no-pv "$delta" 0 none "$j"
  done
  for mode in paper solar; do for k in 1 2 4; do for delta in 0.03 0.05; do
    for c in none voltvar-integral voltwatt voltvar-voltwatt; do
      j=$("$GRIDRL" -q evaluate --model "$model" --loads shapes --controller "$c" \
          --episodes "$EPISODES" --hours test --scenario "$mode" --pv-scale "$k" \
          --delta "$delta" --json | tail -n 1)
      row "$source_pu" "$mode" "$delta" "$k" "$c" "$j"
    done
  done; done; done
done
mv "$csv" "$OUT/lv_case.csv"
echo "wrote $OUT/lv_case.csv"
