#!/usr/bin/env python3
"""OpenDSS's EnergyMeter registers and export files for gridrl's tests
(tests/powerflow/energy_meters_test.cc, tap_export_test.cc).

Compiles SCRIPT with OpenDSS (dss-python), runs the -c commands in order, then writes into
OUTDIR every enabled meter's registers at full precision, one line per register:

    meter,register number (1-based),register name,value (repr)

(registers.csv) and OpenDSS's own Export Meters file (--export meters, the default) or Export
Taps file (--export taps), moved there under the name OpenDSS gave it.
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
    ap.add_argument("--export", choices=["meters", "taps"], default="meters")
    args = ap.parse_args()
    out = os.path.abspath(args.out)  # compile changes OpenDSS's working directory
    try:
        from dss import DSS
    except ImportError as e:
        print(f"dss-python is not importable: {e}", file=sys.stderr)
        return 3
    DSS.AllowForms = False
    text = DSS.Text
    text.Command = "clear"
    text.Command = f'compile "{os.path.abspath(args.script)}"'
    for c in args.command:
        text.Command = c
    os.makedirs(out, exist_ok=True)
    text.Command = f'set datapath="{out}"'  # the export goes there, not beside the script
    meters = DSS.ActiveCircuit.Meters
    with open(os.path.join(out, "registers.csv"), "w") as f:
        i = meters.First
        while i > 0:
            for k, (name, value) in enumerate(zip(meters.RegisterNames, meters.RegisterValues)):
                f.write(f"{meters.Name},{k + 1},{name},{value!r}\n")
            i = meters.Next
    text.Command = f"export {args.export}"
    written = text.Result
    shutil.move(written, os.path.join(out, os.path.basename(written)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
