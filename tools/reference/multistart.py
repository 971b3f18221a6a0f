"""Multistart over (t_f, T), deduplication of local optima, mesh refinement."""
import math

import numpy as np

import ocp

CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def start_set(cost, period, c_factor):
    """The coarse scan of starts: 6 target phases x 3 durations (splines), 12 phases (path)."""
    if cost == "path":
        return [(k / 12 * period, 1.0) for k in range(12)]
    f = (c_factor or 1.0) ** (-1.0 / 3.0)
    Ts = [0.1 * f, 0.35 * f, 0.8 * f]
    return [(k / 6 * period, T * period) for k in range(6) for T in Ts]


def same(a, b, period):
    dtf = abs((a["t_f"] - b["t_f"] + period / 2) % period - period / 2)
    if dtf > 1e-4:
        return False
    if a["T"] is not None and abs(a["T"] - b["T"]) > 1e-4:
        return False
    return abs(a["value"] - b["value"]) <= 1e-6 * max(abs(a["value"]), abs(b["value"]), 1e-300)


def solve_case(coarse, fine, current, t0, c, scale, cost, c_factor, window=0.10, seeds=(), detail=None, warm=(),
               warm_solver=None, keep_z=False):
    """coarse/fine: ocp.Transcription at K and 2K.  t0 in time units of the current gait.
    seeds: extra (t_f, T) starts, e.g. the optima of a neighbouring case.
    detail: optional function of a fine solve result (with its "z"), returning a dict of extra fields
    for `best` and each entry of `optima` (e.g. the active set of joint limits).
    warm: extra starts given as whole coarse-mesh solution vectors z (e.g. another problem's optima), solved
    with (t_f, T) free from z directly (no phase 1), by warm_solver (a transcription of the coarse mesh, e.g.
    with other IPOPT options; default coarse); they count as starts.
    keep_z: also return optima_z, the coarse (K) solution vectors of the optima (numpy; not JSON)."""
    P = coarse.target.period
    x0 = np.asarray(current.eval(t0)).ravel()
    v0 = np.asarray(current.eval(t0, 1)).ravel()
    starts = start_set(cost, P, c_factor) + [(tf, T if T is not None else 1.0) for tf, T in seeds]
    found = []
    for tf, T in starts:
        z0 = coarse.hermite_guess(x0, v0, tf, T)
        if cost != "path":
            # phase 1: (t_f, T) fixed at the start values; phase 2: both free
            r0 = coarse.solve(z0, x0, v0, c, scale, fix=True)
            if r0["status"] in CONVERGED:
                z0 = r0["z"]
        r = coarse.solve(z0, x0, v0, c, scale)
        ok = r["status"] in CONVERGED and r["gmax"] < 1e-7 and math.isfinite(r["value"])
        if ok:
            found.append(r)
    for z0 in warm:
        r = (warm_solver or coarse).solve(np.asarray(z0, dtype=float), x0, v0, c, scale)
        if r["status"] in CONVERGED and r["gmax"] < 1e-7 and math.isfinite(r["value"]):
            found.append(r)
    nstarts = len(starts) + len(warm)
    nconv = len(found)
    found.sort(key=lambda r: r["value"])
    distinct = []
    for r in found:
        if not any(same(r, q, P) for q in distinct):
            distinct.append(r)
    if not distinct:
        return {"starts": nstarts, "converged_starts": 0, "best": None, "optima": []}
    vbest = distinct[0]["value"]
    kept = [r for r in distinct if r["value"] <= vbest + window * abs(vbest)]
    refined = []
    for r in kept:
        z1 = fine.interpolate_from(coarse, r["z"])
        q = fine.solve(z1, x0, v0, c, scale)
        q["coarse_value"] = r["value"]
        q["coarse_z"] = r["z"]
        q["refined_ok"] = q["status"] in CONVERGED and q["gmax"] < 1e-7
        # the re-solve must stay at the same optimum (else the coarse optimum was a mesh artefact
        # or the warm start fell into another basin): then it is dropped
        dtf = abs((q["t_f"] - r["t_f"] + P / 2) % P - P / 2)
        dT = 0.0 if r["T"] is None else abs(q["T"] - r["T"])
        q["moved"] = dtf > 1e-3 or dT > 1e-3
        q["refinement_error"] = abs(q["value"] - r["value"]) / abs(q["value"])
        if q["refined_ok"] and not q["moved"]:
            refined.append(q)
    dropped = len(kept) - len(refined)
    refined.sort(key=lambda q: q["value"])
    uniq = []
    for q in refined:
        if not any(same(q, u, P) for u in uniq):
            uniq.append(q)
    if not uniq:
        return {"starts": nstarts, "converged_starts": nconv, "best": None, "optima": []}
    vb = uniq[0]["value"]
    uniq = [q for q in uniq if q["value"] <= vb + window * abs(vb)]
    b = uniq[0]
    out = {
        "starts": nstarts, "converged_starts": nconv,
        "best": {"t_f": b["t_f"], "T": b["T"], "value": b["value"], "J": b["J"],
                 "max_abs_joint_angle": b["max_abs_joint_angle"]},
        "refinement_error": b["refinement_error"],
        "refinement_errors": [q["refinement_error"] for q in uniq],
        "dropped_on_refinement": dropped,
        "optima": [{"t_f": q["t_f"], "T": q["T"], "value": q["value"]} for q in uniq],
        "distinct_optima_all": len(distinct),
    }
    if keep_z:
        out["optima_z"] = [q["coarse_z"] for q in uniq]
    if detail is not None:
        out["best"].update(detail(b))
        for o, q in zip(out["optima"], uniq):
            o.update(detail(q))
    return out
