# shellcheck shell=bash disable=SC2034  # sourced by the studies, which use these variables
# Shared settings of the studies. Override any of these in the environment.
# A study run again resumes its training runs (train_run below: a complete one is left as it
# is) and redoes its evaluations and figures; delete $OUT, or set another OUT, to start over.
#   DATA      the ISU 240-node data folder (default: ../shared/data/iowa240 beside the repo)
#   GRIDRL    the CLI (default: build/gridrl)
#   OUT       where results go (default: out/<study>)
#   TRAIN_ARGS extra options for every `gridrl train` (e.g. "--init-log-std -1")
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
DATA=${DATA:-$ROOT/../shared/data/iowa240}
GRIDRL=${GRIDRL:-$ROOT/build/gridrl}
MODEL=$DATA/opendss/Master.dss
LOADS=$DATA/loads/csv/load_index.csv
if [ ! -x "$GRIDRL" ]; then echo "build gridrl first (scripts/setup): $GRIDRL" >&2; exit 2; fi
if [ ! -f "$MODEL" ] || [ ! -f "$LOADS" ]; then
  echo "the Iowa data is not at $DATA (set DATA=...)" >&2; exit 2
fi
FEEDER=(--model "$MODEL" --loads "$LOADS")
read -r -a TRAIN_EXTRA <<< "${TRAIN_ARGS:-}"

# train_run DIR OPTION...: `gridrl train OPTION... --out DIR`, or, when DIR already holds a
# run, `gridrl train OPTION... --resume DIR` (gridrl refuses options that contradict the run's
# saved settings, so a changed study fails loudly instead of mixing two settings).
train_run() {
  local dir=$1
  shift
  if [ -f "$dir/checkpoint.pt" ]; then
    echo "(resuming the run in $dir; delete it to start over)" >&2
    "$GRIDRL" train "$@" --resume "$dir"
  else
    "$GRIDRL" train "$@" --out "$dir"
  fi
}

# json_field JSON KEY: the value of KEY in a one-line JSON object such as `evaluate --json`
# prints (numbers and plain strings; no nesting).
json_field() {
  local v
  v=$(printf '%s\n' "$1" | sed -n "s/.*\"$2\":\(\"[^\"]*\"\|[^,}]*\).*/\1/p")
  if [ -z "$v" ]; then echo "no \"$2\" in: $1" >&2; return 1; fi
  v=${v#\"}
  echo "${v%\"}"
}

# The columns of a study's sensitivity.csv (gridrl report draws its bar charts), and one row:
# sensitivity_row SCENARIO DELTA K CONTROLLER JSON (an `evaluate --json` line).
SENSITIVITY_HEADER="scenario,delta,k,controller,mean_episode_reward,violation_fraction,final_violation_fraction,v_max_pu,mean_p_over_penv,curtailment_fraction,mean_q_over_s,model"
sensitivity_row() {
  local line="$1,$2,$3,$4" key
  for key in mean_episode_reward violation_fraction final_violation_fraction v_max_pu \
      mean_p_over_penv curtailment_fraction mean_q_over_s; do
    line="$line,$(json_field "$5" "$key")"
  done
  echo "$line,$MODEL"
}

# launch COMMAND...: runs it in the background, at most JOBS (default 1) at a time; `wait` for
# the rest at the end. A job that fails stops the study at the next launch or wait.
LAUNCHED=0
launch() {
  if [ "$LAUNCHED" -ge "${JOBS:-1}" ]; then wait -n; LAUNCHED=$((LAUNCHED - 1)); fi
  "$@" &
  LAUNCHED=$((LAUNCHED + 1))
}
