"""Geometry and default-time-penalty checks against the reference data.

    python tools/reference/check.py

1. Connection A and metric of the three-link swimmers (both fluids) at the two shapes of
   tests/data/reference/sysplotter_three_link.json, computed by sysplotter: max relative error
   (max |difference| / max |entry| per matrix).
2. The default time penalties (target gait's period-mean cost rate) against the `time_penalty`
   of tests/data/reference/swimmer_transitions.json.
Exits non-zero if an error exceeds 1e-12.
"""
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import gaits  # noqa: E402
import geometry  # noqa: E402
import ocp  # noqa: E402


def main():
    ref = json.load(open(os.path.join(ROOT, "tests/data/reference/sysplotter_three_link.json")))
    worst = 0.0
    for key, spec in [("viscous_3link", "three_link_viscous"), ("perfect_fluid_3link", "three_link_perfect")]:
        s = geometry.Swimmer(geometry.load_spec(os.path.join(ROOT, "specs", spec + ".toml")))
        for case in ref[key]:
            A = np.array(s.A_fun(case["shape"]))
            M = np.array(s.M_fun(case["shape"]))
            eA = np.abs(A - np.array(case["connection"])).max() / np.abs(case["connection"]).max()
            eM = np.abs(M - np.array(case["metric"])).max() / np.abs(case["metric"]).max()
            worst = max(worst, eA, eM)
            print(f"{spec} r={case['shape']}: connection rel err {eA:.2e}, metric rel err {eM:.2e}")
    print(f"geometry: max relative error vs sysplotter {worst:.2e}")
    st = json.load(open(os.path.join(ROOT, "tests/data/reference/swimmer_transitions.json")))
    g = gaits.load_gaits(os.path.join(ROOT, "specs/gaits/three_link.toml"))["turning"]
    s = geometry.Swimmer(geometry.load_spec(os.path.join(ROOT, "specs/three_link_perfect.toml")))
    worst_c = 0.0
    for cost in ("acceleration", "torque"):
        c = ocp.default_time_penalty(s, cost, g)
        r = st["time_penalty"][cost]
        e = abs(c - r) / abs(r)
        worst_c = max(worst_c, e)
        print(f"default c {cost}: {c!r} vs reference {r!r}, rel err {e:.2e}")
    ok = worst < 1e-12 and worst_c < 1e-12
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
