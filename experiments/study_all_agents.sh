#!/usr/bin/env bash
# Paper §VI-B: all load-bus agents under deep PV penetration. Trains the joint P/Q decentralized
# policy, then compares bus voltages (final states) under no control, proportional Volt-VAR,
# integral Volt-VAR and the learned policy; histogram of P/p_env under the policy.
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/study_all_agents}
ITERATIONS=${ITERATIONS:-20}
EPISODES=${EPISODES:-100}
SEED=${SEED:-1}
train_run "$OUT/train" "${FEEDER[@]}" "${TRAIN_EXTRA[@]}" --agents all --policy decentralized --reward global \
  --iterations "$ITERATIONS" --seed "$SEED"
mkdir -p "$OUT/compare"
for c in none voltvar voltvar-integral "policy:$OUT/train"; do
  name=${c%%:*}
  [ "$name" = policy ] && name=learned
  "$GRIDRL" evaluate "${FEEDER[@]}" --agents all --controller "$c" --episodes "$EPISODES" \
    --seed 100000 --hours test --out "$OUT/compare/$name" --json | tail -n 1 > "$OUT/compare/$name.json"
done
"$GRIDRL" report "$OUT/compare"
"$GRIDRL" report "$OUT/train" --out "$OUT/train"
echo "figures in $OUT/compare/figures and $OUT/train/figures"
