#!/usr/bin/env python3
"""OpenDSS's source power and total losses of a snapshot, for gridrl's tests
(tests/powerflow/reference_test.cc).

Runs the commands given with -c in order through OpenDSS (dss-python, the DSS C-API engine),
then re-solves at tolerance 1e-10 (MaxIterations 500), as the reference answers in ../shared
were made, and prints one line:

    source_kw source_kvar losses_kw losses_kvar

the source power delivered (positive) and the circuit's total losses (Circuit.Losses), in kW and
kvar. Exit status 3 (and a message) when dss-python is not importable.
"""
import argparse
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-c", dest="commands", action="append", default=[],
                        help="an OpenDSS command, run in order (repeatable)")
    args = parser.parse_args()
    try:
        from dss import DSS
    except ImportError as e:
        print(f"dss-python is not importable: {e}", file=sys.stderr)
        return 3
    DSS.AllowForms = False
    text = DSS.Text
    text.Command = "clear"
    for c in args.commands:
        text.Command = c
    text.Command = "set maxiterations=500"
    text.Command = "set tolerance=1e-10"
    text.Command = "solve"
    ckt = DSS.ActiveCircuit
    if not ckt.Solution.Converged:
        print("OpenDSS did not converge at tolerance 1e-10", file=sys.stderr)
        return 1
    p, q = ckt.TotalPower  # kW, kvar; negative = delivered
    lp, lq = ckt.Losses  # W, var
    print(f"{-p:.12g} {-q:.12g} {lp / 1e3:.12g} {lq / 1e3:.12g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
