#!/usr/bin/env python3
"""Power flow from Python: load a feeder, scale every load, watch the voltage range move.

    PYTHONPATH=build/python /usr/bin/python3 python/examples/powerflow.py [SCRIPT.dss]

Without a script, the built-in feeder. set_loads takes the whole vector at once (one copy), so
a sweep costs one solve per point.
"""

import sys

sys.path = [p for p in sys.path if not p.endswith("/python/examples")]
import gridrl  # noqa: E402


def main():
    c = gridrl.Circuit.from_dss(sys.argv[1]) if len(sys.argv) > 1 else gridrl.Circuit.builtin()
    print(c.solve())
    kw, kvar = c.load_powers  # the script's own powers
    for scale in (0.5, 1.0, 1.5, 2.0):
        c.set_loads(scale * kw, scale * kvar)
        s = c.solve()
        pu = c.voltages_pu[c.voltages_pu > 0]  # nodes without a voltage base have 0
        print(f"loads x {scale:3.1f} ({scale * kw.sum():8.1f} kW): {s.iterations} iterations, "
              f"V {pu.min():.4f} .. {pu.max():.4f} pu, source {c.source_power_kva.real:9.1f} kW")


if __name__ == "__main__":
    main()
