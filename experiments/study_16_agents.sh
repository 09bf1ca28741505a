#!/usr/bin/env bash
# Paper §VI-A: 16 agents, centralized vs decentralized PPO, several seeds; training curves with
# the spread and the reward-0 threshold, and parameter counts (paper: 8352 vs 672).
#   experiments/study_16_agents.sh            (ITERATIONS=10 SEEDS="1 2 3" by default)
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/study_16_agents}
ITERATIONS=${ITERATIONS:-10}
SEEDS=${SEEDS:-1 2 3}
for policy in decentralized centralized; do
  for seed in $SEEDS; do
    echo "== $policy seed $seed"
    train_run "$OUT/$policy/seed$seed" "${FEEDER[@]}" "${TRAIN_EXTRA[@]}" --agents 16 \
      --policy "$policy" --reward global --iterations "$ITERATIONS" --seed "$seed"
  done
done
# docs/studies.md reads the curves against the paper's criterion, reward 0.
"$GRIDRL" report "$OUT" --reward-zero
echo "figures in $OUT/figures"
