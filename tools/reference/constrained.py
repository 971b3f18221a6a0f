"""Reference optima with joint limits |alpha_j(t)| <= L: tests/data/constrained/three_link.json.

    python tools/reference/constrained.py run [--max-cases N]   # solve, cache per case
    python tools/reference/constrained.py assemble              # write the JSON file
    python tools/reference/constrained.py table                 # print a summary table
    python tools/reference/constrained.py refine --K 40 80 160  # binding cases on finer meshes, in the JSON

Every subcommand takes --limits L... --t0 T0... [--out FILE] to work on another set of cases (acceleration
cost, c_factor 1, every limit x every t0; cached under their own ids), e.g. the tighter limits of
tests/data/constrained/three_link_tight.json:

    python tools/reference/constrained.py run --limits 2.2 2.0 --t0 0.5 0.4 --out tests/data/constrained/three_link_tight.json

With such a set, --cost (default acceleration), --system (default three_link_perfect; "five_link" means
five_link_perfect, the spec specs/<system>.toml), --gaits (default specs/gaits/three_link.toml) and
--from/--to (default forward -> turning) choose another problem, e.g. tests/data/constrained/five_link.json:

    python tools/reference/constrained.py run --system five_link --gaits specs/gaits/five_link.toml --cost torque --limits 2.5 --t0 0.16666666666666666 0.25 --out tests/data/constrained/five_link.json

Each case is solved twice with atlas.py's machinery (same transcriptions, default time penalty,
multistart, K = 10 -> 20 refinement): once unconstrained and once with the joint limits imposed as
bounds on the position states at every node (ocp.Transcription.limited).  The constrained
multistart gets, besides the usual starts, the unconstrained optima of the same case and the
constrained optima of the nearest solved t0 as seeds.  Per-case results are cached as JSON in
$GSREF_CONSTRAINED_CACHE (default /work/scratch-ref/cache-constrained), never in atlas.py's cache.

`refine` re-solves the binding cases of the written JSON file on finer meshes (see refine_cases) and
updates them in place; it needs only the JSON file, not the cache.
"""
import argparse
import json
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import atlas  # noqa: E402
import gaits as gaitmod  # noqa: E402
import multistart  # noqa: E402
import ocp  # noqa: E402

ROOT = atlas.ROOT
CACHE = os.environ.get("GSREF_CONSTRAINED_CACHE", "/work/scratch-ref/cache-constrained")
OUT = os.path.join(ROOT, "tests", "data", "constrained", "three_link.json")
LIMIT = 2.3
ACTIVE_TOL = 1e-6
# another set of cases (--limits, --t0, --out, optionally --cost, --system, --gaits, --from, --to):
# None = the default file's 14 cases at LIMIT
CUSTOM = None
# --warm-unconstrained: the constrained multistart also starts from the unconstrained optima's whole K = 10
# solutions with the joint angles clipped to +-L (not only from Hermite guesses at their (t_f, T), which can
# fall into other basins: seen for the six-link torque cases), solved with FINE_OPTIONS (with the default
# adaptive barrier the clipped warm start of the six-link t0 = 1/3 case left for another basin)
WARM = False
DEFAULT_PROBLEM = {"system": "three_link_perfect", "gaits": "specs/gaits/three_link.toml",
                   "from": "forward", "to": "turning"}


def problem():
    """system, gaits, from, to of the case set (the default three-link problem unless CUSTOM names another)."""
    p = dict(DEFAULT_PROBLEM)
    if CUSTOM is not None:
        p.update({k: CUSTOM[k] for k in DEFAULT_PROBLEM if CUSTOM.get(k) is not None})
    return p


def case_list():
    """The cases, in priority order."""
    cases = []

    pb = problem()

    def add(cost, t0, L=LIMIT):
        cases.append(dict(family="constrained_" + pb["system"].replace("_perfect", ""), system=pb["system"],
                          gaits=pb["gaits"], **{"from": pb["from"], "to": pb["to"]},
                          cost=cost, c_factor=1, t0=t0, joint_limit=L))
    if CUSTOM is not None:
        for L in CUSTOM["limits"]:
            for t0 in CUSTOM["t0"]:
                add(CUSTOM["cost"], t0, L)
    else:
        for cost, t0 in [("acceleration", 0.5), ("acceleration", 0.45), ("acceleration", 0.55), ("torque", 0.5),
                         ("acceleration", 0.05), ("torque", 0.05), ("acceleration", 0.4), ("acceleration", 0.6),
                         ("torque", 0.45), ("torque", 0.55), ("torque", 0.4), ("torque", 0.6),
                         ("acceleration", 0.9), ("torque", 0.9)]:
            add(cost, t0)
    for c in cases:
        c["id"] = (f"{c['system']}:{c['from']}->{c['to']}:{c['cost']}:c{c['c_factor']:g}:t0={c['t0']:.4f}"
                   f":limit={c['joint_limit']:g}")
    return cases


def cache_path(case):
    safe = case["id"].replace(":", "_").replace(">", "").replace("=", "")
    return os.path.join(CACHE, safe + ".json")


def nearest(case, key):
    """optima (t_f, T) of `key` ("unconstrained" or "constrained") of the nearest cached case of the
    same cost at another t0 (up to 3).  With several limits (--limits) the distance is |dt0| (on the
    circle) + 0.01 |dL|: the same t0 at the nearest other limit comes first (for "unconstrained" it is
    the identical problem)."""
    best_d, seeds = None, []
    for other in case_list():
        if other["id"] == case["id"] or other["cost"] != case["cost"]:
            continue
        p = cache_path(other)
        if not os.path.exists(p):
            continue
        d = abs(other["t0"] - case["t0"])
        d = min(d, 1 - d) + 0.01 * abs(other["joint_limit"] - case["joint_limit"])
        if best_d is None or d < best_d:
            best_d = d
            seeds = [(o["t_f"], o["T"]) for o in json.load(open(p))[key]["optima"]][:3]
    return seeds


# The K = 20 re-solve is a warm start from the interpolated K = 10 optimum.  IPOPT's adaptive barrier
# starts with a large mu, which near an active touch point pushes the iterate off the bound and often
# into another basin (seen at t0 = 0.5: the warm start left the 0.6976 optimum for a 0.7051 one).  The
# fine constrained solver therefore uses a monotone barrier with a small initial mu and bound push.
FINE_OPTIONS = {"ipopt.mu_strategy": "monotone", "ipopt.mu_init": 1e-7,
                "ipopt.bound_push": 1e-9, "ipopt.bound_frac": 1e-9}
_fine = {}


def fine_limited(fi, L):
    key = (id(fi), L)
    if key not in _fine:
        _fine[key] = fi.limited(L, FINE_OPTIONS)
    return _fine[key]


def run_case(case):
    gs = gaitmod.load_gaits(os.path.join(ROOT, case["gaits"]))
    cur = gs[case["from"]]
    cost = case["cost"]
    c = atlas.default_c(case["system"], cost, case["gaits"], case["to"]) * case["c_factor"]
    scale = c
    co = atlas.transcription(case["system"], cost, case["gaits"], case["to"], atlas.K_COARSE)
    fi = atlas.transcription(case["system"], cost, case["gaits"], case["to"], 2 * atlas.K_COARSE)
    t0 = case["t0"] * cur.period
    out = dict(case)
    out["time_penalty"] = c
    # unconstrained, exactly as atlas.py does (seeds: nearest unconstrained case of this file)
    t = time.time()
    free = multistart.solve_case(co, fi, cur, t0, c, scale, cost, case["c_factor"],
                                 seeds=nearest(case, "unconstrained"), keep_z=WARM)
    warm = []
    for z in free.pop("optima_z", []):
        z = np.array(z, dtype=float)
        idx = co.position_bound_indices()
        z[idx] = np.clip(z[idx], -case["joint_limit"], case["joint_limit"])
        warm.append(z)
    free["seconds"] = time.time() - t
    out["unconstrained"] = free
    # constrained: same starts plus the unconstrained optima and the nearest constrained optima
    col = co.limited(case["joint_limit"])
    fil = fine_limited(fi, case["joint_limit"])
    seeds = [(o["t_f"], o["T"]) for o in free["optima"]][:3] + nearest(case, "constrained")

    def detail(q):
        return {"max_abs_joint_angle_nodes": q["max_abs_joint_angle_nodes"],
                "active_arcs": fil.active_arcs(q["z"], q["lam_x"], tol=ACTIVE_TOL)}
    t = time.time()
    res = multistart.solve_case(col, fil, cur, t0, c, scale, cost, case["c_factor"], seeds=seeds, detail=detail,
                                warm=warm, warm_solver=fine_limited(co, case["joint_limit"]) if warm else None)
    res["warm_starts"] = len(warm)
    res["seconds"] = time.time() - t
    out["constrained"] = res
    return out


def cmd_run(args):
    os.makedirs(CACHE, exist_ok=True)
    done = 0
    for case in case_list():
        p = cache_path(case)
        if os.path.exists(p):
            continue
        t = time.time()
        r = run_case(case)
        print(f"  ({time.time() - t:.0f} s)", flush=True)
        with open(p + ".tmp", "w") as f:
            json.dump(r, f)
        os.replace(p + ".tmp", p)
        print(row(r), flush=True)
        done += 1
        if args.max_cases and done >= args.max_cases:
            break


def row(r):
    u, k = r["unconstrained"]["best"], r["constrained"]["best"]
    if u is None or k is None:
        return f"{r['id']}: no optimum (unconstrained {u is not None}, constrained {k is not None})"
    arcs = "; ".join(f"j{a['joint']} {a['bound']} t=[{a['t_entry']:.4f}, {a['t_exit']:.4f}]"
                     for a in k["active_arcs"]) or "none"
    return (f"{r['id']}: free {u['value']:.10g} (max|a| {u['max_abs_joint_angle']:.4f}) limited {k['value']:.10g} "
            f"(+{(k['value'] - u['value']) / abs(u['value']):.3e}, max|a| {k['max_abs_joint_angle']:.7f}) "
            f"arcs {arcs} ref {r['constrained']['refinement_error']:.1e} "
            f"{r['unconstrained']['seconds']:.0f}+{r['constrained']['seconds']:.0f}s")


ABOUT = ("Reference optima of gait transitions of gaitspline's three-link perfect-fluid swimmer with joint limits "
         "|alpha_j(t)| <= joint_limit imposed, computed independently of gaitspline's solver by "
         "tools/reference/constrained.py (Python, CasADi, IPOPT), with the machinery of tools/reference/atlas.py "
         "(see the about field of tests/data/atlas/three_link.json for the geometry, transcription, multistart "
         "and refinement). The limits are simple bounds on the joint-angle states at every node of the "
         "Gauss-Legendre collocation (interval starts, the 5 collocation points per interval, the end point), "
         "exact there; between nodes the degree-5 polynomial may exceed the limit by at most the interpolation "
         "error (max_abs_joint_angle is sampled densely, 40 points per interval; max_abs_joint_angle_nodes is "
         "the maximum over the nodes). Each case is solved unconstrained (unconstrained: same multistart as "
         "the atlas, seeds from the nearest unconstrained case of this file) and constrained (same starts plus "
         "the unconstrained optima of the case and the constrained optima of the nearest t0 as seeds); both at "
         "K = 10 for the multistart and K = 20 for the reported numbers (refinement_error: relative change of "
         "best.value); the constrained K = 20 warm-start re-solve uses IPOPT's monotone barrier with mu_init "
         "1e-7 and bound_push = bound_frac = 1e-9 (the default adaptive barrier pushed warm starts off active "
         "touch points into other basins). active_arcs: for each joint and bound, the maximal intervals where the dense sampling has "
         "|alpha_j| >= joint_limit - 1e-6 (s in normalised time [0, 1], t = T s physical time from the start of "
         "the transition), the nodes inside each arc and IPOPT's bound multipliers lam_x there, in units of the "
         "objective J + cT (upper bound: lam >= 0, lower bound: lam <= 0; discrete multipliers, i.e. the "
         "measure of the node's share of the arc). time_penalty: the default c (c_factor 1).")


def about():
    """ABOUT, naming the case set's swimmer (unchanged for the three-link files)."""
    system = problem()["system"]
    if system == DEFAULT_PROBLEM["system"]:
        return ABOUT
    base = system.replace("_perfect", "")
    name = base.replace("_", "-")
    text = (ABOUT.replace("three-link perfect-fluid swimmer", name + " perfect-fluid swimmer")
            .replace("tests/data/atlas/three_link.json", f"tests/data/atlas/{base}.json"))
    if WARM:
        text += (" Warm starts (--warm-unconstrained): the constrained multistart also starts from each "
                 "unconstrained optimum's whole K = 10 solution with the joint angles clipped to +-joint_limit at "
                 "every node, (t_f, T) free, solved with the monotone small-mu options of the K = 20 re-solve "
                 "(counted in starts; warm_starts says how many).")
    if atlas.EXPAND_MAX_K is not None:
        text += (f" Memory (--expand-max-K {atlas.EXPAND_MAX_K}): the NLPs of the meshes K <= {atlas.EXPAND_MAX_K} "
                 "were expanded to CasADi SX as usual, those of the finer meshes were kept as MX graphs (the same "
                 "NLP, exact Hessian and IPOPT options; the iterates agree with the expanded solver's up to "
                 "round-off), because the expanded solvers of the finer meshes would not fit in memory.")
    return text


def refine_note(Ks):
    ks = ", ".join(str(k) for k in Ks)
    return (" The binding cases (binding: true) were then refined on finer meshes by "
            f"'constrained.py refine --K {' '.join(str(k) for k in Ks)}', which needs only this file: each is re-solved "
            "at K = 10 (Hermite guess at the case's K = 20 optimum t_f, T, phase 1 with t_f, T fixed, phase 2 free with "
            "the monotone small-mu options above), at K = 20 (warm start from the interpolated K = 10 optimum; it "
            f"reproduces the multistart's K = 20 value) and at K = {ks}, each warm-started from the previous mesh's "
            "optimum interpolated onto the finer mesh, with the same degree 5, tolerances, IPOPT options and the "
            "limits at every node as the K = 20 re-solve. For those cases best, active_arcs and relative_increase are "
            f"from the finest mesh (K = {Ks[-1]}), refinement_error is the relative change of the value between the "
            "two finest meshes, and meshes lists every mesh: K, value, t_f, T, J, max_abs_joint_angle(_nodes), "
            "active_arcs, IPOPT status, iterations, gmax, the wall time of the solve (seconds) and of building "
            "that mesh's transcription (build_seconds, shared by the cases of the same cost); optima (with their active arcs) "
            "remain the K = 20 multistart's. The non-binding cases are the K = 20 results unchanged.")


def custom_flags():
    if CUSTOM is None:
        return ""
    pb, extra = problem(), ""
    if pb["system"] != DEFAULT_PROBLEM["system"]:
        extra += " --system " + pb["system"]
    for k in ("gaits", "from", "to"):
        if pb[k] != DEFAULT_PROBLEM[k]:
            extra += f" --{k} " + pb[k]
    if CUSTOM["cost"] != "acceleration":
        extra += " --cost " + CUSTOM["cost"]
    def num(x):     # short when exact (2.2, 0.5), else the full repr (0.16666666666666666)
        return f"{x:g}" if float(f"{x:g}") == x else repr(x)
    if atlas.EXPAND_MAX_K is not None:
        extra += f" --expand-max-K {atlas.EXPAND_MAX_K}"
    if WARM:
        extra += " --warm-unconstrained"
    return (extra + " --limits " + " ".join(num(L) for L in CUSTOM["limits"]) + " --t0 "
            + " ".join(num(t) for t in CUSTOM["t0"]) + " --out " + os.path.relpath(OUT, ROOT))


def command(refine_Ks=None):
    fl = custom_flags()
    cmd = f"python tools/reference/constrained.py run{fl} && python tools/reference/constrained.py assemble{fl}"
    if refine_Ks:
        cmd += f" && python tools/reference/constrained.py refine{fl} --K " + " ".join(str(k) for k in refine_Ks)
    return cmd


def cmd_assemble(args):
    cases = []
    for case in case_list():
        p = cache_path(case)
        if not os.path.exists(p):
            continue
        r = json.load(open(p))
        u, k = r["unconstrained"], r["constrained"]
        if u["best"] is None or k["best"] is None:
            continue
        cases.append({
            "id": r["id"], "system": r["system"], "gaits": r["gaits"], "from": r["from"], "to": r["to"],
            "cost": r["cost"], "t0": r["t0"], "time_penalty": r["time_penalty"], "c_factor": r["c_factor"],
            "joint_limit": r["joint_limit"],
            "best": k["best"], "refinement_error": k["refinement_error"], "optima": k["optima"],
            "active_arcs": k["best"]["active_arcs"],
            "starts": k["starts"], "converged_starts": k["converged_starts"],
            **({"warm_starts": k["warm_starts"]} if k.get("warm_starts") else {}),
            "binding": u["best"]["max_abs_joint_angle"] > r["joint_limit"],
            "relative_increase": (k["best"]["value"] - u["best"]["value"]) / abs(u["best"]["value"]),
            "unconstrained": {"best": u["best"], "refinement_error": u["refinement_error"],
                              "optima": u["optima"], "starts": u["starts"],
                              "converged_starts": u["converged_starts"]},
            "seconds": {"unconstrained": u["seconds"], "constrained": k["seconds"]},
        })
    doc = {"about": about(), "generator": "tools/reference/constrained.py",
           "command": command(),
           "versions": atlas.versions(), "cases": cases}
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(OUT, len(cases))


# ---- refinement of the binding cases on finer meshes -------------------------------------------------
def fine_mesh(case, K):
    """The K = 20 re-solve's transcription (degree, tolerances, FINE_OPTIONS, the limit at every node) at
    mesh K, not cached: at K = 160 one expanded IPOPT solver of the torque problem takes ~5 GB, so the
    unconstrained solver is dropped before the limited one is built and each mesh is freed after use."""
    g = gaitmod.load_gaits(os.path.join(ROOT, case["gaits"]))[case["to"]]
    tr = ocp.Transcription(atlas.geom(case["system"]), case["cost"], g, K=K, d=atlas.DEGREE, tol=1e-11,
                           max_iter=300, expand=atlas.expand(K))
    tr.solver = None
    return tr.limited(case["joint_limit"], FINE_OPTIONS)


def refine_cases(cases, Ks, log=print):
    """Re-solve cases of the JSON file (same cost) at K = 10, 20 and each K in Ks (increasing, > 20).

    K = 10: the multistart's coarse solve (phase 1 with t_f, T fixed, default options; phase 2 free,
    FINE_OPTIONS) from the Hermite guess at the case's K = 20 optimum (t_f, T) (meshes[K=20] if the case
    was refined before, else best); K = 20: the multistart's fine re-solve (FINE_OPTIONS), warm-started
    from the interpolated K = 10 optimum, which must reproduce the file's K = 20 value; each further K:
    the same transcription at K (fine_mesh), warm-started from the previous mesh's optimum interpolated
    onto the new mesh.  Mesh by mesh over all the cases, so that one transcription per K is built.
    Returns the list of meshes per case."""
    cost = cases[0]["cost"]
    assert all(cs["cost"] == cost and cs["joint_limit"] == cases[0]["joint_limit"] for cs in cases)
    L = cases[0]["joint_limit"]
    st = []
    for case in cases:
        gs = gaitmod.load_gaits(os.path.join(ROOT, case["gaits"]))
        cur = gs[case["from"]]
        c = atlas.default_c(case["system"], cost, case["gaits"], case["to"]) * case["c_factor"]
        if abs(c - case["time_penalty"]) > 1e-12 * abs(c):
            raise RuntimeError(f"{case['id']}: time penalty {c} != file's {case['time_penalty']}")
        t0 = case["t0"] * cur.period
        st.append({"case": case, "c": c, "P": gs[case["to"]].period,
                   "x0": np.asarray(cur.eval(t0)).ravel(), "v0": np.asarray(cur.eval(t0, 1)).ravel(),
                   "old20": next((m for m in case.get("meshes", []) if m["K"] == 2 * atlas.K_COARSE), None)
                   or case["best"], "meshes": [], "z": None})

    def record(s, tr, r, seconds, build):
        case, meshes, P = s["case"], s["meshes"], s["P"]
        arcs = tr.active_arcs(r["z"], r["lam_x"], tol=ACTIVE_TOL)
        ok = r["status"] in multistart.CONVERGED and r["gmax"] < 1e-7
        m = {"K": tr.K, "value": r["value"], "t_f": r["t_f"], "T": r["T"], "J": r["J"],
             "max_abs_joint_angle": r["max_abs_joint_angle"],
             "max_abs_joint_angle_nodes": r["max_abs_joint_angle_nodes"],
             "active_arcs": arcs, "status": r["status"], "iters": r["iters"], "gmax": r["gmax"],
             "seconds": seconds, "build_seconds": build}
        arc_s = "; ".join(f"j{a['joint']} {a['bound']} s=[{a['s_entry']:.6f}, {a['s_exit']:.6f}] "
                          f"nodes {len(a['node_s'])} sum lam {a.get('multiplier_sum', 0):.8g}" for a in arcs)
        log(f"{case['id']}\n  K={tr.K:3d} value {r['value']:.13g} t_f {r['t_f']:.10f} T {r['T']:.10f} "
            f"{r['status']} it {r['iters']} gmax {r['gmax']:.1e} max|a| {r['max_abs_joint_angle']:.8f} "
            f"(nodes {r['max_abs_joint_angle_nodes']:.10f}) {seconds:.1f}s (build {build:.0f}s)  {arc_s}")
        if not ok:
            raise RuntimeError(f"{case['id']}: K = {tr.K} did not converge ({r['status']}, gmax {r['gmax']:.1e})")
        if meshes:
            prev = meshes[-1]
            dtf = abs((r["t_f"] - prev["t_f"] + P / 2) % P - P / 2)
            if dtf > 1e-3 or abs(r["T"] - prev["T"]) > 1e-3:
                raise RuntimeError(f"{case['id']}: K = {tr.K} moved away from the K = {prev['K']} optimum")
        meshes.append(m)
        s["z"] = r["z"]

    # K = 10, as the multistart's coarse solve
    case0 = cases[0]
    t = time.time()
    base = atlas.transcription(case0["system"], cost, case0["gaits"], case0["to"], atlas.K_COARSE)
    co, cof = base.limited(L), fine_limited(base, L)
    build = time.time() - t
    def near20(s, r):
        P = s["P"]
        return (r["status"] in multistart.CONVERGED and r["gmax"] < 1e-7
                and abs((r["t_f"] - s["old20"]["t_f"] + P / 2) % P - P / 2) <= 1e-3
                and abs(r["T"] - s["old20"]["T"]) <= 1e-3)

    def warm_from_unconstrained(s, starts):
        # --warm-unconstrained, as the run's warm starts: solve the case unconstrained at K = 10 from the same
        # starts (phase 1 fixed, phase 2 free, default options); each unconstrained optimum reached (within 1e-3
        # in t_f and T of one of the file's unconstrained optima) is clipped to +-L at every node and re-solved
        # with the limits and FINE_OPTIONS, until that lands at the K = 20 optimum
        x0, v0, c, P = s["x0"], s["v0"], s["c"], s["P"]
        targets = [(o["t_f"], o["T"]) for o in s["case"]["unconstrained"]["optima"]]
        tried = set()
        for tf, T in starts:
            z0 = base.hermite_guess(x0, v0, tf, T)
            r0 = base.solve(z0, x0, v0, c, c, fix=True)
            ru = base.solve(r0["z"] if r0["status"] in multistart.CONVERGED else z0, x0, v0, c, c)
            if ru["status"] not in multistart.CONVERGED or ru["gmax"] >= 1e-7:
                continue
            hit = [i for i, (tf_, T_) in enumerate(targets)
                   if abs((ru["t_f"] - tf_ + P / 2) % P - P / 2) <= 1e-3 and abs(ru["T"] - T_) <= 1e-3]
            if not hit or hit[0] in tried:
                continue
            tried.add(hit[0])
            z = np.array(ru["z"], dtype=float)
            idx = base.position_bound_indices()
            z[idx] = np.clip(z[idx], -L, L)
            r = cof.solve(z, x0, v0, c, c)
            if near20(s, r):
                log(f"  K = 10: the unconstrained optimum {hit[0]} (reached from the start ({tf:.6f}, {T:.6f})), "
                    "clipped to the limits, lands there")
                return r
        return None

    for s in st:
        x0, v0, c = s["x0"], s["v0"], s["c"]
        t = time.time()
        z0 = co.hermite_guess(x0, v0, s["old20"]["t_f"], s["old20"]["T"])
        r0 = co.solve(z0, x0, v0, c, c, fix=True)
        if r0["status"] in multistart.CONVERGED:
            z0 = r0["z"]
        r = cof.solve(z0, x0, v0, c, c)
        if not near20(s, r):
            # the start at the K = 20 optimum's (t_f, T) fell into another basin (seen for the five-link
            # torque case: the Hermite guess at fixed (t_f, T) finds another path): redo the multistart's
            # coarse solves (its starts and the case's unconstrained optima as seeds, phase 1 fixed, phase 2
            # free, both with the default options, as in multistart.solve_case) until one lands within 1e-3
            # in t_f and T of the K = 20 optimum
            case = s["case"]
            log(f"{case['id']}\n  K = 10 from the K = 20 optimum's (t_f, T) went to t_f {r['t_f']:.6f} T {r['T']:.6f} "
                f"(value {r['value']:.10g}); trying the multistart's starts")
            starts = (multistart.start_set(cost, s["P"], case["c_factor"])
                      + [(o["t_f"], o["T"]) for o in case["unconstrained"]["optima"]][:3])
            # with --warm-unconstrained the run's warm starts are tried first (its optima may come from them)
            r = warm_from_unconstrained(s, starts) if WARM else None
            for tf, T in (starts if r is None else []):
                z0 = co.hermite_guess(x0, v0, tf, T)
                r0 = co.solve(z0, x0, v0, c, c, fix=True)
                if r0["status"] in multistart.CONVERGED:
                    z0 = r0["z"]
                r = co.solve(z0, x0, v0, c, c)
                if near20(s, r):
                    log(f"  K = 10: the start (t_f, T) = ({tf:.6f}, {T:.6f}) lands there")
                    break
            else:
                if r is None or not near20(s, r):
                    raise RuntimeError(f"{case['id']}: no K = 10 start reaches the K = 20 optimum")
        record(s, co, r, time.time() - t, build)
    prev_tr = co
    for K in [2 * atlas.K_COARSE] + sorted(set(Ks)):
        t = time.time()
        if K == 2 * atlas.K_COARSE:
            tr = fine_limited(atlas.transcription(case0["system"], cost, case0["gaits"], case0["to"], K), L)
        else:
            tr = fine_mesh(case0, K)
        build = time.time() - t
        for s in st:
            x0, v0, c = s["x0"], s["v0"], s["c"]
            t = time.time()
            r = tr.solve(tr.interpolate_from(prev_tr, s["z"]), x0, v0, c, c)
            record(s, tr, r, time.time() - t, build)
            if K == 2 * atlas.K_COARSE:
                dv = abs(r["value"] - s["old20"]["value"]) / abs(s["old20"]["value"])
                log(f"  K = 20 reproduces the file's K = 20 value to {dv:.1e} (relative)")
                if dv > 1e-8:
                    raise RuntimeError(f"{s['case']['id']}: K = 20 value {r['value']} != file's "
                                       f"{s['old20']['value']}")
        # free the finished mesh's solvers before the next mesh is built (interpolate_from needs only the
        # mesh); K = 10 and 20 also drop atlas.py's and fine_limited's cached transcriptions of that mesh
        # (the five-link torque solvers take ~1.2 and ~2.5 GB there)
        if K == 2 * atlas.K_COARSE:
            for t_ in [base, co, cof] + [v for k, v in list(atlas._trans.items()) if k[4] in (atlas.K_COARSE, K)]:
                t_.solver = None
            for k in [k for k in atlas._trans if k[4] in (atlas.K_COARSE, K)]:
                del atlas._trans[k]
            _fine.clear()
        tr.solver = None
        prev_tr = tr
    return [s["meshes"] for s in st]


def cmd_refine(args):
    Ks = sorted(set(args.K))
    if not Ks or Ks[0] <= 2 * atlas.K_COARSE:
        raise SystemExit("refine: --K must list meshes finer than K = 20")
    doc = json.load(open(OUT))
    todo = [cs for cs in doc["cases"] if cs["binding"] and (not args.only or cs["id"] in args.only)]
    for cost, L in sorted({(cs["cost"], cs["joint_limit"]) for cs in todo}, key=lambda x: (x[0], -x[1])):
        group = [cs for cs in todo if cs["cost"] == cost and cs["joint_limit"] == L]
        for case, meshes in zip(group, refine_cases(group, Ks, log=lambda s: print(s, flush=True))):
            fin, prev = meshes[-1], meshes[-2]
            case["best"] = {k: fin[k] for k in ("t_f", "T", "value", "J", "max_abs_joint_angle",
                                                 "max_abs_joint_angle_nodes", "active_arcs")}
            case["active_arcs"] = fin["active_arcs"]
            case["refinement_error"] = abs(fin["value"] - prev["value"]) / abs(fin["value"])
            case["meshes"] = meshes
            u = case["unconstrained"]["best"]["value"]
            case["relative_increase"] = (fin["value"] - u) / abs(u)
            print(f"{case['id']}: refinement_error (K = {prev['K']} -> {fin['K']}) "
                  f"{case['refinement_error']:.2e}", flush=True)
    doc["about"] = about() + refine_note(Ks)
    doc["command"] = command(Ks)
    doc["versions"] = atlas.versions()
    with open(OUT + ".tmp", "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(OUT + ".tmp", OUT)
    print(OUT)


def cmd_table(args):
    for case in case_list():
        p = cache_path(case)
        if os.path.exists(p):
            print(row(json.load(open(p))))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    cs = argparse.ArgumentParser(add_help=False)
    cs.add_argument("--limits", type=float, nargs="+", default=None,
                    help="joint limits (rad) of another case set (with --t0, --out), e.g. 2.2 2.0")
    cs.add_argument("--t0", type=float, nargs="+", default=None, help="start phases of that set, e.g. 0.5 0.4")
    cs.add_argument("--cost", default="acceleration", help="cost of that set (default acceleration)")
    cs.add_argument("--out", default=None, help="its JSON file (required with --limits)")
    cs.add_argument("--system", default=None,
                    help="perfect-fluid swimmer of that set, e.g. five_link (= five_link_perfect); default three_link_perfect")
    cs.add_argument("--gaits", default=None, help="gait file of that set, e.g. specs/gaits/five_link.toml")
    cs.add_argument("--from", dest="from_", default=None, help="current gait (default forward)")
    cs.add_argument("--to", default=None, help="target gait (default turning)")
    cs.add_argument("--expand-max-K", dest="expand_max_K", type=int, default=None,
                    help="expand the NLP to SX only for meshes K <= this; finer meshes keep the MX graph (same NLP, "
                         "far less memory, ~2.5x slower per iteration); default: expand every mesh")
    cs.add_argument("--warm-unconstrained", dest="warm_unconstrained", action="store_true",
                    help="the constrained multistart also starts from the unconstrained optima's K = 10 solutions, "
                         "joint angles clipped to the limits")
    r = sub.add_parser("run", parents=[cs])
    r.add_argument("--max-cases", type=int, default=0)
    sub.add_parser("assemble", parents=[cs])
    sub.add_parser("table", parents=[cs])
    r = sub.add_parser("refine", parents=[cs],
                       help="re-solve the binding cases of the JSON file on finer meshes, in place")
    r.add_argument("--K", type=int, nargs="+", required=True, help="meshes finer than K = 20, e.g. 40 80")
    r.add_argument("--only", nargs="*", default=None, help="case ids (default: all binding cases)")
    a = ap.parse_args()
    atlas.EXPAND_MAX_K = a.expand_max_K
    WARM = a.warm_unconstrained
    if a.limits is not None or a.t0 is not None:
        if a.limits is None or a.t0 is None or a.out is None:
            raise SystemExit("--limits, --t0 and --out go together")
        system = a.system
        if system is not None and not system.endswith("_perfect"):
            if system.endswith("_viscous"):
                raise SystemExit("--system: joint-limited transitions are for the perfect fluid only")
            system += "_perfect"
        CUSTOM = {"limits": a.limits, "t0": a.t0, "cost": a.cost, "system": system, "gaits": a.gaits,
                  "from": a.from_, "to": a.to}
        OUT = os.path.abspath(a.out)
    elif a.out is not None or any(x is not None for x in (a.system, a.gaits, a.from_, a.to)):
        raise SystemExit("--out, --system, --gaits, --from and --to need --limits and --t0")
    {"run": cmd_run, "assemble": cmd_assemble, "table": cmd_table, "refine": cmd_refine}[a.cmd](a)
