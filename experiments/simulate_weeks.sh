#!/usr/bin/env bash
# Seven summer and seven winter test days on Iowa 240 (docs/simulate.md, "Seven summer and
# seven winter days"): gridrl simulate at hourly steps for MPPT, each IEEE 1547 rule and the
# learned default (trained on the training days in the solar scenario: on frozen hours, and on
# 100-minute windows of the day, --episode-time-step 60), each day from the
# regulators' settled state, summed per season; then the summer days again with measurement
# noise and with outages. Writes $OUT/<season>/day<D>/<controller>/ (gridrl report on a
# day's folder draws its controllers side by side) and $OUT/table.md.
#   SUMMER, WINTER  the days (1-based day of the data; default: test days, every 5th)
#   ITERATIONS      training iterations of the learned policies (default 40)
source "$(dirname "$0")/common.sh"
OUT=${OUT:-$ROOT/out/simulate_weeks}
SUMMER=${SUMMER:-"160 165 170 175 180 185 190"}
WINTER=${WINTER:-"5 10 15 20 25 30 35"}
ITERATIONS=${ITERATIONS:-40}
mkdir -p "$OUT"

train_run "$OUT/policy" "${FEEDER[@]}" --scenario solar --iterations "$ITERATIONS" --quiet \
  "${TRAIN_EXTRA[@]}"
train_run "$OUT/policy-days" "${FEEDER[@]}" --scenario solar --episode-time-step 60 \
  --iterations "$ITERATIONS" --quiet "${TRAIN_EXTRA[@]}"
CONTROLLERS=(none voltvar voltvar-integral voltvar-stable voltwatt voltvar-voltwatt
             "policy:$OUT/policy" "policy:$OUT/policy-days")

# run SEASON DAYS EXTRA...: one simulate per day into $OUT/SEASON/day<D>/<controller>.
run() {
  local season=$1 days=$2 c name
  shift 2
  for c in "${CONTROLLERS[@]}"; do
    name=$c
    [ "$c" = "policy:$OUT/policy" ] && name=learned
    [ "$c" = "policy:$OUT/policy-days" ] && name=learned-days
    for d in $days; do
      launch "$GRIDRL" -q simulate "${FEEDER[@]}" --controller "$c" --start "$d" --days 1 \
        "$@" --out "$OUT/$season/day$d/$name" > /dev/null
    done
  done
  wait
  LAUNCHED=0
}
run summer "$SUMMER"
run winter "$WINTER"
run summer-noise "$SUMMER" --measurement-noise 0.005
run summer-outage "$SUMMER" --outage 0.1

/usr/bin/python3 - "$OUT" <<'PY'
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
order = ["none", "voltvar", "voltvar-integral", "voltvar-stable", "voltwatt",
         "voltvar-voltwatt", "learned", "learned-days"]
lines = []
for season in ["summer", "winter", "summer-noise", "summer-outage"]:
    lines += [f"**{season}**", "",
              "| controller | agent-min outside A | outside B | V min | V max | PV available MWh | curtailed | Q absorbed MVArh | losses MWh | tap ops | failed steps |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in order:
        runs = [json.loads(p.read_text())["figures"]
                for p in sorted((out / season).glob(f"day*/{c}/summary.json"))]
        if not runs:
            continue
        s = lambda k: sum(r[k] for r in runs)
        taps = sum(sum(r["tap_operations"].values()) for r in runs)
        avail = s("pv_available_kwh")
        curt = s("pv_curtailed_kwh") / avail if avail > 0 else 0
        lines.append(f"| {c} | {s('agent_minutes_outside_range_a'):.0f} | "
                     f"{s('agent_minutes_outside_range_b'):.0f} | "
                     f"{min(r['v_min_pu'] for r in runs):.4f} | {max(r['v_max_pu'] for r in runs):.4f} | "
                     f"{avail / 1000:.1f} | {100 * curt:.2f}% | {s('q_absorbed_kvarh') / 1000:.1f} | "
                     f"{s('losses_kwh') / 1000:.2f} | {taps} | {s('failed_steps')} |")
    lines.append("")
(out / "table.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
PY
