"""Generate the reference atlas: tests/data/atlas/<family>.json.

    python tools/reference/atlas.py run [--only FAMILY] [--max-cases N]   # solve, cache per case
    python tools/reference/atlas.py assemble                             # write the JSON files

Per-case results are cached as JSON in $GSREF_CACHE (default /work/scratch-ref/cache), so a run
can be interrupted and restarted; `assemble` writes every family file from the cache.
"""
import argparse
import json
import os
import platform
import sys
import time

import casadi as ca
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import geometry  # noqa: E402
import gaits as gaitmod  # noqa: E402
import multistart  # noqa: E402
import ocp  # noqa: E402

CACHE = os.environ.get("GSREF_CACHE", "/work/scratch-ref/cache")
K_COARSE, DEGREE = 10, 5
CFS = [1, 4, 0.25, 10, 0.1, 2, 0.5]
# None: every transcription's NLP is expanded to SX (fast, memory-hungry); an integer: only meshes with
# K <= EXPAND_MAX_K are, finer ones keep the MX graph (ocp.Transcription(expand=False); constrained.py
# --expand-max-K, for the six-link torque cases whose expanded K = 20 solvers do not fit in memory)
EXPAND_MAX_K = None


def t0_set(n, shift=0.37):
    return [(k + shift) / n for k in range(n)]


def case_list():
    """All cases, in priority order (the run works down this list)."""
    cases = []
    main = "specs/gaits/three_link.toml"
    extra = "tests/data/atlas/gaits/three_link_extra.toml"
    dirs = [("forward", "turning"), ("turning", "forward")]

    def add(family, sysbase, gfile, pair, cost, cf, t0s):
        for t0 in t0s:
            system = sysbase + ("_viscous" if cost == "path" else "_perfect")
            cases.append(dict(family=family, system=system, gaits=gfile, **{"from": pair[0], "to": pair[1]},
                              cost=cost, c_factor=None if cost == "path" else cf, t0=t0))
    T6 = t0_set(6)
    T4 = t0_set(4)
    T2 = t0_set(2)
    xpairs = [("forward", "turning_right"), ("forward_small", "forward"), ("turning", "turning_right")]
    g4, g5, g6 = "specs/gaits/four_link.toml", "specs/gaits/five_link.toml", "specs/gaits/six_link.toml"
    for pair in dirs:
        add("three_link", "three_link", main, pair, "path", None, T6)
    for pair in xpairs:
        add("three_link", "three_link", extra, pair, "path", None, T6)
    for pair in dirs:
        for cost in ("acceleration", "torque"):
            add("three_link", "three_link", main, pair, cost, 1, T4)
    for pair in xpairs:
        for cost in ("acceleration", "torque"):
            add("three_link", "three_link", extra, pair, cost, 1, T2)
    # cheap path cases of every family
    for pair in dirs:
        add("four_link", "four_link", g4, pair, "path", None, T4)
        add("five_link", "five_link", g5, pair, "path", None, T4)
        add("six_link", "six_link", g6, pair, "path", None, t0_set(3))
        add("three_link", "three_link", main, pair, "path", None, t0_set(12, 0.61))
    for cf in (4, 0.25, 10, 0.1, 2, 0.5):
        for pair in dirs:
            for cost in ("acceleration", "torque"):
                add("three_link", "three_link", main, pair, cost, cf, T2)
    add("four_link", "four_link", g4, dirs[0], "acceleration", 1, t0_set(1))
    add("four_link", "four_link", g4, dirs[0], "torque", 1, t0_set(1))
    add("five_link", "five_link", g5, dirs[0], "acceleration", 1, t0_set(1))
    add("four_link", "four_link", g4, dirs[1], "acceleration", 1, t0_set(1))
    add("four_link", "four_link", g4, dirs[1], "torque", 1, t0_set(1))
    add("six_link", "six_link", g6, dirs[0], "acceleration", 1, t0_set(1))
    # higher-N splines (the six-link torque model's expanded M.M graph is left out: memory)
    add("five_link", "five_link", g5, dirs[0], "torque", 1, t0_set(1))
    add("five_link", "five_link", g5, dirs[1], "acceleration", 1, t0_set(1))
    add("five_link", "five_link", g5, dirs[1], "torque", 1, t0_set(1))
    add("five_link", "five_link", g5, dirs[0], "acceleration", 1, t0_set(2, 0.87))
    add("six_link", "six_link", g6, dirs[1], "acceleration", 1, t0_set(1))
    for cf in (4, 0.25, 10, 0.1, 2, 0.5):
        for pair in dirs:
            for cost in ("acceleration", "torque"):
                add("three_link", "three_link", main, pair, cost, cf, t0_set(2, 0.87))
    for pair in dirs:
        for cost in ("acceleration", "torque"):
            add("four_link", "four_link", g4, pair, cost, 1, t0_set(4, 0.61))
    # denser path sweeps (cheap)
    for pair in xpairs:
        add("three_link", "three_link", extra, pair, "path", None, t0_set(12, 0.61))
    for pair in dirs:
        add("four_link", "four_link", g4, pair, "path", None, t0_set(12, 0.61))
        add("five_link", "five_link", g5, pair, "path", None, t0_set(12, 0.61))
        add("six_link", "six_link", g6, pair, "path", None, t0_set(12, 0.61))
    for c in cases:
        cf = "" if c["c_factor"] is None else f":c{c['c_factor']:g}"
        c["id"] = f"{c['system']}:{c['from']}->{c['to']}:{c['cost']}{cf}:t0={c['t0']:.4f}"
    return cases


_geoms, _trans, _cdef = {}, {}, {}


def geom(system):
    if system not in _geoms:
        _geoms[system] = geometry.Swimmer(geometry.load_spec(os.path.join(ROOT, "specs", system + ".toml")))
    return _geoms[system]


def transcription(system, cost, gfile, to, K):
    key = (system, cost, gfile, to, K)
    if key not in _trans:
        g = gaitmod.load_gaits(os.path.join(ROOT, gfile))[to]
        _trans[key] = ocp.Transcription(geom(system), cost, g, K=K, d=DEGREE, tol=1e-11,
                                        max_iter=100 if K == K_COARSE else 300, expand=expand(K))
    return _trans[key]


def expand(K):
    """whether the transcription at mesh K is expanded to SX (see EXPAND_MAX_K)"""
    return EXPAND_MAX_K is None or K <= EXPAND_MAX_K


def default_c(system, cost, gfile, to):
    key = (system, cost, gfile, to)
    if key not in _cdef:
        g = gaitmod.load_gaits(os.path.join(ROOT, gfile))[to]
        _cdef[key] = ocp.default_time_penalty(geom(system), cost, g)
    return _cdef[key]


def cache_path(case):
    safe = case["id"].replace(":", "_").replace(">", "").replace("=", "")
    return os.path.join(CACHE, safe + ".json")


def run_case(case):
    gs = gaitmod.load_gaits(os.path.join(ROOT, case["gaits"]))
    cur, tgt = gs[case["from"]], gs[case["to"]]
    cost = case["cost"]
    if cost == "path":
        c, scale = None, 1e-2
    else:
        c0 = default_c(case["system"], cost, case["gaits"], case["to"])
        c = c0 * case["c_factor"]
        scale = c
    co = transcription(case["system"], cost, case["gaits"], case["to"], K_COARSE)
    fi = transcription(case["system"], cost, case["gaits"], case["to"], 2 * K_COARSE)
    # seeds: the optima of the nearest already-solved case of the same group (other t0)
    seeds = []
    best_d = None
    for other in case_list():
        if other["id"] == case["id"] or any(other[k] != case[k] for k in
                                            ("system", "cost", "gaits", "from", "to", "c_factor")):
            continue
        p = cache_path(other)
        if not os.path.exists(p):
            continue
        d = abs(other["t0"] - case["t0"])
        d = min(d, 1 - d)
        if best_d is None or d < best_d:
            best_d = d
            seeds = [(o["t_f"], o["T"]) for o in json.load(open(p))["optima"]][:3]
    t = time.time()
    res = multistart.solve_case(co, fi, cur, case["t0"] * cur.period, c, scale, cost, case["c_factor"],
                                seeds=seeds)
    out = dict(case)
    out["time_penalty"] = c
    out.update(res)
    out["seconds"] = time.time() - t
    return out


def cmd_run(args):
    os.makedirs(CACHE, exist_ok=True)
    done = 0
    for case in case_list():
        if args.only and case["family"] != args.only:
            continue
        if args.cost and case["cost"] != args.cost:
            continue
        p = cache_path(case)
        if os.path.exists(p):
            continue
        r = run_case(case)
        with open(p + ".tmp", "w") as f:
            json.dump(r, f)
        os.replace(p + ".tmp", p)
        b = r["best"]
        print(f"{r['id']}: {r['converged_starts']}/{r['starts']} best "
              f"{None if b is None else (round(b['t_f'], 5), b['T'] and round(b['T'], 5), b['value'])} "
              f"opt {len(r['optima'])} ref {r.get('refinement_error', 0):.1e} {r['seconds']:.1f}s", flush=True)
        done += 1
        if args.max_cases and done >= args.max_cases:
            break


def versions():
    import subprocess
    import casadi
    code = ("import casadi as ca; x = ca.SX.sym('x'); "
            "s = ca.nlpsol('s', 'ipopt', {'x': x, 'f': x**2}, {'ipopt.print_level': 5, 'print_time': 0}); s(x0=1)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout
    ipopt = "unknown"
    for line in out.splitlines():
        if "Ipopt version" in line:
            ipopt = line.split("Ipopt version")[1].split(",")[0].strip()
    return {"casadi": casadi.__version__, "ipopt": ipopt, "numpy": np.__version__,
            "python": platform.python_version()}


ABOUT = ("Reference optima of gait transitions of gaitspline's bundled planar N-link swimmers, computed "
         "independently of gaitspline's solver by tools/reference (Python, CasADi, IPOPT). Geometry: the "
         "swimmer's connection and reduced metric derived in CasADi from the spec (link poses by SE(2) "
         "composition, shape Jacobians by symbolic differentiation, viscous RFT drag or ellipse added mass, "
         "Schur-complement reduction); checked against sysplotter's numbers in "
         "tests/data/reference/sysplotter_three_link.json (max relative error ~2e-15). Method: direct "
         "Gauss-Legendre collocation, degree 5, K = 10 intervals for the multistart and re-solved at K = 20 "
         "from the interpolated solution (the reported numbers are the K = 20 ones; refinement_error is the "
         "relative change of best.value). Splines (perfect fluid): states (x, v), control xddot, objective "
         "J + c T with J = int g(a,a) dt (acceleration, a the covariant acceleration) or int |F|^2_cometric dt "
         "(torque, F = M a), x(0), v(0) from the current gait at t0, x(T), v(T) on the target gait at free "
         "t_f, T free in [0.003, 20] periods; time_penalty c = c_factor times the target gait's period-mean "
         "cost rate. Path (viscous): T = 1, minimise the energy int v^T D v dt (constant-speed shortest path); "
         "value = pathlength; T and J null. IPOPT with exact Hessian, tol 1e-11, mu adaptive. Starts: "
         "splines 6 target phases x 3 durations (0.1, 0.35, 0.8 periods scaled by c_factor^(-1/3)), plus up to 3 "
         "seeds (the optima of the nearest solved case of the same group, other t0), each solved first with "
         "(t_f, T) fixed at the start values and then with both free; path 12 "
         "target phases. A start counts as converged if IPOPT reports success and the constraint violation is "
         "< 1e-7. Distinct optima: deduplicated by t_f mod period and T within 1e-4 and value within 1e-6 "
         "relative; optima lists those within 10 % of the best (each re-solved at K = 20), best first. "
         "t0 in periods of the current gait; t_f and T in time units (all bundled gaits have period 1). "
         "max_abs_joint_angle: max over joints of |alpha| along the best optimum, sampled 40 times per "
         "interval. Joint limits are not imposed.")


def cmd_assemble(args):
    fams = {}
    ver = versions()
    for case in case_list():
        p = cache_path(case)
        if not os.path.exists(p):
            continue
        r = json.load(open(p))
        if r["best"] is None:
            continue
        uniq = []
        for o in r["optima"]:
            if not any(multistart.same(o, u, 1.0) for u in uniq):
                uniq.append(o)
        r["optima"] = uniq
        fams.setdefault(case["family"], []).append({
            "id": r["id"], "system": r["system"], "gaits": r["gaits"], "from": r["from"], "to": r["to"],
            "cost": r["cost"], "t0": r["t0"], "time_penalty": r["time_penalty"], "c_factor": r["c_factor"],
            "best": r["best"], "refinement_error": r["refinement_error"], "optima": r["optima"],
            "starts": r["starts"], "converged_starts": r["converged_starts"],
        })
    outdir = os.path.join(ROOT, "tests", "data", "atlas")
    for fam, cases in fams.items():
        doc = {"about": ABOUT, "generator": "tools/reference/atlas.py",
               "command": f"python tools/reference/atlas.py run --only {fam} && python tools/reference/atlas.py assemble",
               "versions": ver, "cases": cases}
        with open(os.path.join(outdir, fam + ".json"), "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        print(fam, len(cases))


def cmd_summary(args):
    from collections import Counter
    outdir = os.path.join(ROOT, "tests", "data", "atlas")
    tot, nopt, worst, multi = 0, 0, (0.0, None), 0
    for fam in ("three_link", "four_link", "five_link", "six_link"):
        p = os.path.join(outdir, fam + ".json")
        if not os.path.exists(p):
            continue
        cases = json.load(open(p))["cases"]
        tot += len(cases)
        print(f"{fam}.json: {len(cases)} cases")
        cnt = Counter((c["system"], c["cost"], c["c_factor"], c["from"] + "->" + c["to"]) for c in cases)
        for k, v in sorted(cnt.items(), key=lambda kv: str(kv[0])):
            print(f"  {k[0]} {k[1]} c_factor={k[2]} {k[3]}: {v}")
        for c in cases:
            nopt += len(c["optima"])
            multi += len(c["optima"]) > 1
            if c["refinement_error"] > worst[0]:
                worst = (c["refinement_error"], c["id"])
    print(f"total {tot} cases, {nopt} distinct optima within 10 % ({multi} cases with more than one); "
          f"max refinement error {worst[0]:.1e} ({worst[1]})")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--only")
    r.add_argument("--max-cases", type=int, default=0)
    r.add_argument("--cost", help="only cases of this cost (path, acceleration, torque)")
    sub.add_parser("assemble")
    sub.add_parser("list")
    sub.add_parser("summary")
    a = ap.parse_args()
    if a.cmd == "run":
        cmd_run(a)
    elif a.cmd == "assemble":
        cmd_assemble(a)
    elif a.cmd == "summary":
        cmd_summary(a)
    else:
        cl = case_list()
        print(len(cl))
        from collections import Counter
        print(Counter(c["family"] for c in cl))
