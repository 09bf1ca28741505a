#!/usr/bin/env python3
"""OpenDSS's Export Monitors files for gridrl's tests (tests/powerflow/monitors_test.cc).

Compiles SCRIPT with OpenDSS (dss-python), runs the -c commands in order, then exports every
Monitor (Export Monitors NAME) and moves each file into OUTDIR under the name OpenDSS gave it.
Exit status 3 (and a message) when dss-python is not importable.
"""
import argparse
import os
import shutil
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("script")
    ap.add_argument("-c", "--command", action="append", default=[])
    ap.add_argument("--out", required=True)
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
    mons = DSS.ActiveCircuit.Monitors
    names = []
    i = mons.First
    while i > 0:
        names.append(mons.Name)
        i = mons.Next
    os.makedirs(args.out, exist_ok=True)
    for name in names:
        text.Command = f"export monitors {name}"
        written = text.Result
        shutil.move(written, os.path.join(args.out, os.path.basename(written)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
