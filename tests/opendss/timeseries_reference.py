#!/usr/bin/env python3
"""OpenDSS's answer to a time-series run, for gridrl's tests (tests/powerflow/time_modes_test.cc).

Compiles SCRIPT with OpenDSS (dss-python, the DSS C-API engine), runs the commands given with
-c in order, then solves STEPS time steps one at a time ("Set number=1" + "Solve", which runs
the same per-step body as one Solve of STEPS steps: dss_capi's SolveDaily/SolveYearly/SolveDuty
advance the clock, set the loads and solve once per step) and writes one CSV row per step:

    step,hour,sec,<node>...      node voltages in pu (AllBusVmagPu, AllNodeNames order)

and, with --taps FILE, step,<regcontrol>... tap positions (RegControls.TapNumber).
As a check on that equivalence it also re-runs the whole thing as one Solve of STEPS steps
and fails when the final voltages differ.

Exit status 3 (and a message) when dss-python is not importable.
"""
import argparse
import sys


def run(script, commands, steps, per_step):
    from dss import DSS  # noqa: imported here so that a missing module gets exit status 3
    dss = DSS
    dss.AllowForms = False
    text = dss.Text
    text.Command = "clear"
    text.Command = f'compile "{script}"'
    for c in commands:
        text.Command = c
    ckt = dss.ActiveCircuit
    rows, taps = [], []
    if per_step:
        text.Command = "set number=1"
        for step in range(1, steps + 1):
            text.Command = "solve"
            if not ckt.Solution.Converged:
                raise SystemExit(f"OpenDSS did not converge at step {step}")
            rows.append((step, ckt.Solution.Hour, ckt.Solution.Seconds, list(ckt.AllBusVmagPu)))
            regs = ckt.RegControls
            tap_row = []
            i = regs.First
            while i > 0:
                tap_row.append((regs.Name, regs.TapNumber))
                i = regs.Next
            taps.append(tap_row)
    else:
        text.Command = f"set number={steps}"
        text.Command = "solve"
        rows.append((steps, ckt.Solution.Hour, ckt.Solution.Seconds, list(ckt.AllBusVmagPu)))
    return list(ckt.AllNodeNames), rows, taps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("script")
    ap.add_argument("-c", "--command", action="append", default=[])
    ap.add_argument("--steps", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--taps")
    args = ap.parse_args()
    try:
        import dss  # noqa: F401
    except ImportError as e:
        print(f"dss-python is not importable: {e}", file=sys.stderr)
        return 3
    names, rows, taps = run(args.script, args.command, args.steps, True)
    _, whole, _ = run(args.script, args.command, args.steps, False)
    worst = max(abs(a - b) for a, b in zip(rows[-1][3], whole[-1][3]))
    if worst > 1e-9 or rows[-1][1:3] != whole[-1][1:3]:
        print(f"stepwise and whole runs differ: {worst} pu, clock {rows[-1][1:3]} vs "
              f"{whole[-1][1:3]}", file=sys.stderr)
        return 1
    with open(args.out, "w") as f:
        f.write("step,hour,sec," + ",".join(names) + "\n")
        for step, hour, sec, v in rows:
            f.write(f"{step},{hour},{sec:.6f}," + ",".join(f"{x:.12f}" for x in v) + "\n")
    if args.taps:
        with open(args.taps, "w") as f:
            f.write("step," + ",".join(n for n, _ in taps[0]) + "\n")
            for step, row in enumerate(taps, 1):
                f.write(f"{step}," + ",".join(str(t) for _, t in row) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
