"""Validate the solver against independent reference optima.

    python tools/reference/validate.py swimmer [--costs path,acceleration,torque] [--t0 0.0000,0.2500]
    python tools/reference/validate.py testmetric [--costs ...]

swimmer: the 36 best optima of tests/data/reference/swimmer_transitions.json (three-link demo,
forward -> turning, t0 = k/12); testmetric: tests/data/reference/test_metric_transitions.json
(closed-form metric, c = 1).  Same multistart and mesh as the atlas; prints the relative
agreement of the value (J + cT or length), t_f and T per case.
"""
import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import atlas  # noqa: E402
import gaits as gaitmod  # noqa: E402
import geometry  # noqa: E402
import multistart  # noqa: E402
import ocp  # noqa: E402


def circ(a, b, P):
    return abs((a - b + P / 2) % P - P / 2)


def report(rows):
    worst = max(r[2] for r in rows) if rows else float("nan")
    print(f"{len(rows)} cases, max relative value difference {worst:.2e}, "
          f"{sum(1 for r in rows if r[2] < 1e-7)} within 1e-7")


def swimmer(args):
    ref = json.load(open(os.path.join(ROOT, "tests/data/reference/swimmer_transitions.json")))
    gfile = "specs/gaits/three_link.toml"
    gs = gaitmod.load_gaits(os.path.join(ROOT, gfile))
    rows = []
    for cost in args.costs.split(","):
        system = "three_link_viscous" if cost == "path" else "three_link_perfect"
        co = atlas.transcription(system, cost, gfile, "turning", atlas.K_COARSE)
        fi = atlas.transcription(system, cost, gfile, "turning", 2 * atlas.K_COARSE)
        for key, r in ref[cost].items():
            if args.t0 and key not in args.t0.split(","):
                continue
            c = None if cost == "path" else ref["time_penalty"][cost]
            scale = 1e-2 if cost == "path" else c
            t0 = round(float(key) * 12) / 12  # keys are k/12 printed with %.4f
            res = multistart.solve_case(co, fi, gs["forward"], t0, c, scale, cost, 1.0)
            b = res["best"]
            rv = r["length"] if cost == "path" else r["J_plus_cT"]
            e = abs(b["value"] - rv) / abs(rv)
            dT = None if cost == "path" else abs(b["T"] - r["T"])
            rows.append((cost, key, e))
            print(f"{cost} t0={key}: value {b['value']!r} ref {rv!r} rel {e:.1e}  dt_f {circ(b['t_f'], r['t_f'], 1.0):.1e}"
                  f"  dT {dT if dT is None else f'{dT:.1e}'}  maxabs {b['max_abs_joint_angle']:.6f} ref "
                  f"{r['max_abs_joint_angle']:.6f}  optima {len(res['optima'])}", flush=True)
    report(rows)


def testmetric(args):
    ref = json.load(open(os.path.join(ROOT, "tests/data/reference/test_metric_transitions.json")))
    geom = geometry.ClosedFormMetric()
    cur = gaitmod.gait_from_json(ref["forward_gait"])
    tgt = gaitmod.gait_from_json(ref["turning_gait"])
    rows = []
    for cost in args.costs.split(","):
        key = "geodesic" if cost == "path" else cost
        co = ocp.Transcription(geom, cost, tgt, K=atlas.K_COARSE, d=atlas.DEGREE, max_iter=80)
        fi = ocp.Transcription(geom, cost, tgt, K=2 * atlas.K_COARSE, d=atlas.DEGREE)
        c = None if cost == "path" else ref[key]["time_penalty"]
        for r in ref[key]["transitions"]:
            # T scan in periods of 2 pi: T up to ~10 time units needed here
            res = multistart.solve_case(co, fi, cur, r["t0"], c, 1.0, cost, 0.05)
            b = res["best"]
            rv = r["length"] if cost == "path" else r["J_plus_cT"]
            e = abs(b["value"] - rv) / abs(rv)
            rows.append((cost, r["t0"], e))
            print(f"{cost} t0={r['t0']:.4f}: value {b['value']!r} ref {rv!r} rel {e:.1e} "
                  f"dt_f {circ(b['t_f'], r['t_f'], tgt.period):.1e}", flush=True)
    report(rows)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("which", choices=["swimmer", "testmetric"])
    ap.add_argument("--costs", default="path,acceleration,torque")
    ap.add_argument("--t0", default="")
    a = ap.parse_args()
    swimmer(a) if a.which == "swimmer" else testmetric(a)
