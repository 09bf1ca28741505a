#!/usr/bin/env python3
"""OpenDSS's Export Monitors files for gridrl's tests (tests/powerflow/monitors_test.cc).

Compiles SCRIPT with OpenDSS (dss-python), runs the -c commands in order, then exports every
Monitor (Export Monitors NAME) and moves each file into OUTDIR under the name OpenDSS gave it.

With --steps N (the commands then set up a time mode without solving) it solves N steps one at
a time ("Set number=1" + "Solve", as tests/opendss/timeseries_reference.py does) and after each
writes, for every Monitor's element, the doubles the Monitor samples in single precision to
RAW, one line each:

    step,monitor,V,<re,im of each conductor's voltage>     CktElement.Voltages (volts)
    step,monitor,I,<re,im of each conductor's current>     CktElement.Currents (amps, into it)
    step,monitor,vars,<each state variable>                CktElement.AllVariableValues (PC only)

Exit status 3 (and a message) when dss-python is not importable.
"""
import argparse
import os
import shutil
import sys


def monitor_elements(dss):
    mons = dss.ActiveCircuit.Monitors
    out = []
    i = mons.First
    while i > 0:
        out.append((mons.Name, mons.Element))
        i = mons.Next
    return out


def write_raw(dss, step, monitors, raw):
    ckt = dss.ActiveCircuit
    for name, element in monitors:
        ckt.SetActiveElement(element)
        e = ckt.ActiveCktElement
        rows = [("V", e.Voltages), ("I", e.Currents)]
        if element.lower().startswith(("load.", "pvsystem.")):
            rows.append(("vars", e.AllVariableValues))
        for kind, values in rows:
            raw.write(",".join([str(step), name, kind] + [repr(float(x)) for x in values]) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("script")
    ap.add_argument("-c", "--command", action="append", default=[])
    ap.add_argument("--out", required=True)
    ap.add_argument("--steps", type=int, default=0)
    ap.add_argument("--raw")
    args = ap.parse_args()
    try:
        from dss import DSS
    except ImportError as e:
        print(f"dss-python is not importable: {e}", file=sys.stderr)
        return 3
    text = DSS.Text
    text.Command = "clear"
    text.Command = f'compile "{os.path.abspath(args.script)}"'
    for c in args.command:
        text.Command = c
    monitors = monitor_elements(DSS)
    if args.steps:
        text.Command = "set number=1"
        with open(args.raw, "w") as raw:
            for step in range(1, args.steps + 1):
                text.Command = "solve"
                if not DSS.ActiveCircuit.Solution.Converged:
                    raise SystemExit(f"OpenDSS did not converge at step {step}")
                write_raw(DSS, step, monitors, raw)
    os.makedirs(args.out, exist_ok=True)
    for name, _ in monitors:
        text.Command = f"export monitors {name}"
        written = text.Result
        shutil.move(written, os.path.join(args.out, os.path.basename(written)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
