#!/usr/bin/env bash
# Copies the studies' figures into docs/figures under the names docs/studies.md shows, after
# the studies ran as docs/studies.md says (OUT folders as there). Each line: source, copy.
source "$(dirname "$0")/common.sh"
DOCS=$ROOT/docs/figures
copy() {
  if [ ! -f "$ROOT/$1" ]; then echo "missing $1: run the study first (docs/studies.md)" >&2; exit 2; fi
  cp "$ROOT/$1" "$DOCS/$2"
  echo "$1 -> docs/figures/$2"
}
copy out/study_16_agents/figures/training_curves.png study16_training_curves.png
copy out/study_16_agents_std-1/figures/training_curves.png study16_training_curves_logstd-1.png
copy out/study_all_agents_200/train/figures/training_curves.png all_agents_training_curves.png
copy out/study_all_agents_200/compare/figures/voltage_profile.png all_agents_voltage_profile.png
copy out/study_all_agents_200/compare/figures/p_over_penv_histogram.png \
  all_agents_p_over_penv_histogram.png
copy out/study_joint_vs_q/figures/sensitivity_violations.png joint_vs_q_violations.png
copy out/study_joint_vs_q/figures/sensitivity_curtailment.png joint_vs_q_curtailment.png
copy out/study_learning/figures/sensitivity_violations.png learning_violations.png
copy out/study_learning/figures/sensitivity_curtailment.png learning_curtailment.png
copy out/study_learning/paper-d0.03-k2/compare/figures/voltage_profile.png \
  learning_voltage_profile.png
copy out/study_learning/paper-d0.03-k2/compare/figures/p_over_penv_histogram.png \
  learning_p_over_penv_histogram.png
copy out/study_stability/figures/sensitivity_gap.png stability_gap.png
copy out/simulate_weeks/summer/day175/figures/day_voltages.png simulate_summer_day175_voltages.png
copy out/simulate_weeks/summer/day175/figures/day_taps.png simulate_summer_day175_taps.png
