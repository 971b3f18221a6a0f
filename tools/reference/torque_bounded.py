"""Reference optima with a bound on every joint torque, |F_i(t)| <= tau:
tests/data/constrained/three_link_torque_bounded.json.

    python tools/reference/torque_bounded.py peak --t0 0.25             # unconstrained optimum and its peak |F_i|
    python tools/reference/torque_bounded.py run --case 0.5:0.025 --case 0.5:0.02 [--K 40 80] [--out FILE]

Three-link perfect fluid (three_link_perfect), specs/gaits/three_link.toml, forward -> turning, torque cost,
c_factor 1 (the default time penalty), no joint limits.  The torque is the one of ocp.py's torque cost,
F = M(x) xddot + C(x, v) (C_k = (d_i M_kj - 1/2 d_k M_ij) v^i v^j; identity actuator cometric, so
J = int |F|^2 dt).  The bound is imposed as NLP inequality constraints -tau <= F_i <= tau (rows F_i / 0.02) on every joint
at every collocation point (the d Gauss-Legendre points of each interval, where the control xddot is a
variable) and at both ends of every interval (x, v of the interval's degree-d polynomial, xddot = its
derivative dv/dt; one-sided values, so at interior interval boundaries both the left and the right limit).
The ends matter: the unconstrained optima have their peak torque at t = 0 or t = T, which the Gauss points
never reach.  Between these points the torque of the polynomial solution may exceed tau by the
interpolation error, so it is sampled densely (41 points per interval) and reported.

Per case, with atlas.py's transcriptions and multistart.py (K = 10 starts, K = 20 re-solve, as
constrained.py does for joint limits): the unconstrained multistart (seeds: the nearest solved t0), then
the bounded one (same starts plus the unconstrained optima and the bounded optima of the nearest case as
seeds; the K = 20 re-solve with IPOPT's monotone barrier, mu_init 1e-7, bound_push = bound_frac = 1e-9,
constrained.py's FINE_OPTIONS).  Then the best optimum (bounded and unconstrained) is re-solved on each
mesh of --K (default 40 80), warm-started from the previous mesh's optimum interpolated onto the finer
mesh; refinement_error is |V_K - V_2K| / V_2K of the two finest meshes.  Stage-1 results (K = 10, 20) are
cached per case in $GSREF_TORQUE_CACHE (default /work/scratch-ref/cache-torque), with the optima's z.
constrained.py is imported only for FINE_OPTIONS.
"""
import argparse
import copy
import json
import os
import sys
import time

import casadi as ca
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import atlas  # noqa: E402
import gaits as gaitmod  # noqa: E402
import multistart  # noqa: E402
import ocp  # noqa: E402
from constrained import FINE_OPTIONS  # noqa: E402

ROOT = atlas.ROOT
CACHE = os.environ.get("GSREF_TORQUE_CACHE", "/work/scratch-ref/cache-torque")
OUT = os.path.join(ROOT, "tests", "data", "constrained", "three_link_torque_bounded.json")
PROBLEM = {"system": "three_link_perfect", "gaits": "specs/gaits/three_link.toml", "from": "forward",
           "to": "turning", "cost": "torque", "c_factor": 1}
F_SCALE = 0.02         # the NLP's torque rows are F_i / F_SCALE, bounded by +-tau / F_SCALE
ACTIVE_RTOL = 1e-6     # a node is active when |F_i| >= tau (1 - ACTIVE_RTOL)


def torque_function(geom):
    """F(r, v, w) = M(r) w + C(r, v), exactly the F of ocp.integrands' torque cost."""
    r, M, n = geom.r, geom.M_expr, geom.n
    v = ca.SX.sym("v", n)
    w = ca.SX.sym("w", n)
    Cc = ca.jacobian(M @ v, r) @ v - 0.5 * ca.gradient(ca.bilin(M, v, v), r)
    return ca.Function("F", [r, v, w], [M @ w + Cc])


def lagrange_deriv_matrix(nodes, pts):
    """D[i, j] = l_j'(pts[i]) for the Lagrange basis on nodes."""
    D = np.zeros((len(pts), len(nodes)))
    for j, tj in enumerate(nodes):
        p = np.poly1d([1.0])
        for r, tr in enumerate(nodes):
            if r != j:
                p *= np.poly1d([1.0, -tr]) / (tj - tr)
        D[:, j] = np.polyder(p)(np.asarray(pts))
    return D


class _BoundedSolver:
    """Wraps the IPOPT solver of the bounded NLP so that ocp.Transcription.solve works unchanged: it
    supplies lbg/ubg (0 for the transcription's equalities, +-tau / F_SCALE for the torque rows F_i / F_SCALE) and returns, as
    "g", the constraint violation (equality residuals, and max(0, |F_i| - tau) for the torque rows), which
    solve() reports as gmax.  The last solution's multipliers of the torque rows are kept."""

    def __init__(self, S, ng0, nF, tau):
        self.S, self.ng0, self.nF, self.tau = S, ng0, nF, tau
        b = tau / F_SCALE
        self.lbg = np.concatenate([np.zeros(ng0), -b * np.ones(nF)])
        self.ubg = np.concatenate([np.zeros(ng0), b * np.ones(nF)])
        self.last = None

    def __call__(self, **kw):
        kw["lbg"], kw["ubg"] = self.lbg, self.ubg
        sol = self.S(**kw)
        g = np.array(sol["g"]).ravel()
        Fs = g[self.ng0:] * F_SCALE
        viol = np.concatenate([g[:self.ng0], np.maximum(0.0, np.abs(Fs) - self.tau)])
        self.last = {"lam_g": np.array(sol["lam_g"]).ravel()[self.ng0:], "Fs": Fs}
        out = dict(sol)
        out["g"] = ca.DM(viol)
        return out

    def stats(self):
        return self.S.stats()


class TorqueBounded(ocp.Transcription):
    """A copy of a spline Transcription with |F_i| <= tau at every collocation point (own IPOPT solver)."""

    @classmethod
    def of(cls, tr, tau, ipopt_options=None, raw=None):
        """raw: the IPOPT solver of another TorqueBounded of the same tr and options (the bound is only in
        lbg/ubg, so one solver serves every tau)."""
        t = copy.copy(tr)
        t.__class__ = cls
        t.Fmax = float(tau)
        n, K, d = tr.n, tr.K, tr.d
        nlp = tr._nlp
        z = nlp["x"]
        ncols = K * (d + 1) + 1
        nX, nU = tr.ns * ncols, n * K * d
        i = tr.x_offset()
        Xs = ca.reshape(z[i:i + nX], tr.ns, ncols)
        Us = ca.reshape(z[i + nX:i + nX + nU], n, K * d)
        T = z[1]
        Xc = Xs[:, tr.colcols]
        t.Ffun = torque_function(tr.geom)
        Fc = t.Ffun.map(K * d)(Xc[:n, :], Xc[n:, :], Us)          # n x K d, column = collocation point
        # both ends of every interval: x, v of the interval's polynomial, xddot = its derivative dv/dt
        Le = ca.DM(ocp.lagrange_matrix(tr.tau, [0.0, 1.0]).T)        # (d+1) x 2
        De = ca.DM(lagrange_deriv_matrix(tr.tau, [0.0, 1.0]).T * K)  # d/ds
        xe, ve, we = [], [], []
        for k in range(K):
            Xk = Xs[:, k * (d + 1):(k + 1) * (d + 1)]
            xe.append(ca.mtimes(Xk[:n, :], Le))
            ve.append(ca.mtimes(Xk[n:, :], Le))
            we.append(ca.mtimes(Xk[n:, :], De) / T)
        Fe = t.Ffun.map(2 * K)(ca.horzcat(*xe), ca.horzcat(*ve), ca.horzcat(*we))   # n x 2K
        _, tu = tr.times()
        t.F_s = np.concatenate([tu, np.ravel([[k / K, (k + 1) / K] for k in range(K)])])
        t.F_order = np.argsort(t.F_s, kind="stable")
        g = ca.vertcat(nlp["g"], ca.vec(ca.horzcat(Fc, Fe)) / F_SCALE)
        opts = dict(tr._opts)
        if ipopt_options:
            opts.update(ipopt_options)
        t._nlp = {"x": z, "p": nlp["p"], "f": nlp["f"], "g": g}
        t._opts = opts
        if raw is None:
            raw = ca.nlpsol("S", "ipopt", t._nlp, opts)
        t.raw = raw
        t.solver = _BoundedSolver(raw, tr.ng, n * (K * d + 2 * K), t.Fmax)
        return t

    def solve(self, z0, x0, v0, c, scale, fix=False):
        res = super().solve(z0, x0, v0, c, scale, fix=fix)
        last = self.solver.last
        o = self.F_order                                          # torque sample points in time order
        Fs = last["Fs"].reshape(-1, self.n).T[:, o]               # n x (K d + 2 K) (vec is column-major)
        lam = last["lam_g"].reshape(-1, self.n).T[:, o] * scale / F_SCALE   # per unit torque, units of J + cT
        res["max_abs_torque_nodes"] = float(np.abs(Fs).max())
        res["max_abs_torque_collocation"] = float(np.abs(Fs[:, self.F_s[o] != np.round(self.F_s[o] * self.K) / self.K]).max())
        res["torque_ends"] = [Fs[:, 0].tolist(), Fs[:, -1].tolist()]
        res["max_abs_torque"] = self.max_abs_torque(res["z"])
        res["torque_arcs"] = self.arcs(Fs, lam, res["T"])
        res["torque_multiplier_sum"] = float(np.abs(lam).sum())
        return res

    def dense_torque(self, z, per=40):
        """s (normalised time) and F (n x samples) of the polynomial solution, per + 1 points per interval."""
        return dense_torque(self, z, per)

    def max_abs_torque(self, z, per=40):
        return float(np.abs(self.dense_torque(z, per)[1]).max())

    def arcs(self, Fs, lam, T):
        """Maximal runs of consecutive torque sample points (collocation points and interval ends, in time
        order) where |F_i| >= tau (1 - ACTIVE_RTOL), per joint
        and sign: s of the first and last active point, their physical times, the number of active points
        and the sum of the multipliers (IPOPT's lam_g of the torque rows, converted to units of J + cT per
        unit torque; >= 0 at the upper, <= 0 at the lower bound)."""
        tu = self.F_s[self.F_order]
        out = []
        for j in range(self.n):
            for side, sign in (("upper", 1.0), ("lower", -1.0)):
                act = sign * Fs[j] >= self.Fmax * (1 - ACTIVE_RTOL)
                m = 0
                while m < len(tu):
                    if not act[m]:
                        m += 1
                        continue
                    m1 = m
                    while m1 + 1 < len(tu) and act[m1 + 1]:
                        m1 += 1
                    out.append({"joint": j, "bound": side, "limit": sign * self.Fmax,
                                "s_first": float(tu[m]), "s_last": float(tu[m1]),
                                "t_first": float(T * tu[m]), "t_last": float(T * tu[m1]),
                                "nodes": m1 - m + 1, "multiplier_sum": float(lam[j, m:m1 + 1].sum())})
                    m = m1 + 1
        return out


def dense_torque(tr, z, per=40):
    tf, T, X, U = tr.unpack(z)
    n, K, d, tau = tr.n, tr.K, tr.d, tr.tau
    loc = np.linspace(0, 1, per + 1)
    Lm = ocp.lagrange_matrix(tau, loc)
    Dm = lagrange_deriv_matrix(tau, loc)
    xs, vs, ws, ss = [], [], [], []
    for k in range(K):
        Xk = X[:, k * (d + 1):(k + 1) * (d + 1)]
        xs.append(Xk[:n] @ Lm.T)
        vs.append(Xk[n:] @ Lm.T)
        ws.append(Xk[n:] @ Dm.T * K / T)      # dv/dt = (1/T) dv/ds, ds = dloc / K
        ss.append((k + loc) / K)
    xs, vs, ws = np.hstack(xs), np.hstack(vs), np.hstack(ws)
    F = torque_function(tr.geom) if not hasattr(tr, "Ffun") else tr.Ffun
    Fd = np.array(F.map(xs.shape[1])(xs, vs, ws))
    return np.concatenate(ss), Fd


def peak_torque(tr, z):
    """max |F_i| of a solution of an (unbounded) transcription: (at the collocation points, dense)."""
    tf, T, X, U = tr.unpack(z)
    F = torque_function(tr.geom)
    Xc = X[:, tr.colcols]
    Fn = np.array(F.map(Xc.shape[1])(Xc[:tr.n], Xc[tr.n:], U))
    return float(np.abs(Fn).max()), float(np.abs(dense_torque(tr, z)[1]).max())


# ---- cases -------------------------------------------------------------------------------------------
def case_id(t0, tau):
    p = PROBLEM
    return (f"{p['system']}:{p['from']}->{p['to']}:{p['cost']}:c{p['c_factor']:g}:t0={t0:.4f}"
            + ("" if tau is None else f":torque_limit={tau:g}"))


def cache_path(t0, tau):
    safe = case_id(t0, tau).replace(":", "_").replace(">", "").replace("=", "")
    return os.path.join(CACHE, safe + ".json")


def load(t0, tau):
    p = cache_path(t0, tau)
    return json.load(open(p)) if os.path.exists(p) else None


def save(t0, tau, r):
    os.makedirs(CACHE, exist_ok=True)
    p = cache_path(t0, tau)
    with open(p + ".tmp", "w") as f:
        json.dump(r, f)
    os.replace(p + ".tmp", p)


def nearest(t0, tau, key_t0s):
    """optima (t_f, T) of the nearest cached result (bounded if tau is given, else unconstrained) among
    key_t0s = [(t0, tau)] candidates; distance |dt0| on the circle + |dtau|."""
    best_d, seeds = None, []
    for (t1, tau1) in key_t0s:
        if (t1, tau1) == (t0, tau) or (tau is None) != (tau1 is None):
            continue
        r = load(t1, tau1)
        if r is None:
            continue
        dd = abs(t1 - t0)
        dd = min(dd, 1 - dd) + (0.0 if tau is None else abs(tau1 - tau))
        if best_d is None or dd < best_d:
            best_d, seeds = dd, [(o["t_f"], o["T"]) for o in r["optima"]][:3]
    return seeds


def setup():
    p = PROBLEM
    gs = gaitmod.load_gaits(os.path.join(ROOT, p["gaits"]))
    c = atlas.default_c(p["system"], p["cost"], p["gaits"], p["to"]) * p["c_factor"]
    co = atlas.transcription(p["system"], p["cost"], p["gaits"], p["to"], atlas.K_COARSE)
    fi = atlas.transcription(p["system"], p["cost"], p["gaits"], p["to"], 2 * atlas.K_COARSE)
    return gs[p["from"]], c, co, fi


def unconstrained(t0, known):
    r = load(t0, None)
    if r is not None:
        return r
    cur, c, co, fi = setup()
    keep = {}

    def detail(q):
        keep.setdefault("z", q["z"])     # the first call is for the best optimum
        nodes, dense = peak_torque(fi, q["z"])
        return {"coarse_value": q["coarse_value"], "max_abs_torque_nodes": nodes, "max_abs_torque": dense}
    t = time.time()
    r = multistart.solve_case(co, fi, cur, t0 * cur.period, c, c, "torque", PROBLEM["c_factor"],
                              seeds=nearest(t0, None, known), detail=detail)
    r["seconds"] = time.time() - t
    r["time_penalty"] = c
    r["z20"] = keep["z"].tolist()
    save(t0, None, r)
    return r


_bounded = {}


def bounded_pair(tau):
    if tau not in _bounded:
        cur, c, co, fi = setup()
        t = time.time()
        other = next(iter(_bounded.values()), None)
        _bounded[tau] = (TorqueBounded.of(co, tau, raw=other and other[0].raw),
                         TorqueBounded.of(fi, tau, FINE_OPTIONS, raw=other and other[1].raw), time.time() - t)
    return _bounded[tau]


def bounded(t0, tau, known):
    r = load(t0, tau)
    if r is not None:
        return r
    u = unconstrained(t0, known)
    cur, c, co, fi = setup()
    col, fil, _ = bounded_pair(tau)
    keep = {}

    def detail(q):
        keep.setdefault("z", q["z"])
        return {"coarse_value": q["coarse_value"], "max_abs_torque_nodes": q["max_abs_torque_nodes"],
                "max_abs_torque": q["max_abs_torque"], "torque_arcs": q["torque_arcs"], "torque_ends": q["torque_ends"],
                "torque_multiplier_sum": q["torque_multiplier_sum"]}
    seeds = [(o["t_f"], o["T"]) for o in u["optima"]][:3] + nearest(t0, tau, known)
    t = time.time()
    r = multistart.solve_case(col, fil, cur, t0 * cur.period, c, c, "torque", PROBLEM["c_factor"],
                              seeds=seeds, detail=detail)
    r["seconds"] = time.time() - t
    r["time_penalty"] = c
    if r["best"] is not None:
        r["z20"] = keep["z"].tolist()
    save(t0, tau, r)
    return r


def mesh_record(tr, r, seconds, build):
    m = {"K": tr.K, "value": r["value"], "t_f": r["t_f"], "T": r["T"], "J": r["J"],
         "status": r["status"], "iters": r["iters"], "gmax": r["gmax"], "seconds": seconds, "build_seconds": build}
    for k in ("max_abs_torque_nodes", "max_abs_torque", "torque_arcs", "torque_multiplier_sum", "torque_ends"):
        if k in r:
            m[k] = r[k]
    return m


def refine(cases, Ks, log):
    """Re-solve each case's best bounded and unconstrained optimum on every K of Ks (warm starts)."""
    cur, c, co, fi = setup()
    st = []
    for t0, tau, u, b in cases:
        x0 = np.asarray(cur.eval(t0 * cur.period)).ravel()
        v0 = np.asarray(cur.eval(t0 * cur.period, 1)).ravel()
        st.append({"t0": t0, "tau": tau, "x0": x0, "v0": v0, "uz": np.array(u["z20"]), "bz": np.array(b["z20"]),
                   "umeshes": [], "bmeshes": []})
    prev, prevb = fi, {tau: bounded_pair(tau)[1] for tau in {s["tau"] for s in st}}
    P = fi.target.period
    for K in Ks:
        t = time.time()
        g = gaitmod.load_gaits(os.path.join(ROOT, PROBLEM["gaits"]))[PROBLEM["to"]]
        tr = ocp.Transcription(atlas.geom(PROBLEM["system"]), "torque", g, K=K, d=atlas.DEGREE, tol=1e-11,
                               max_iter=300)
        build_u = time.time() - t
        done_u = {}
        for s in st:
            key = s["t0"]
            if key in done_u:
                s["umeshes"].append(done_u[key][0]); s["uz"] = done_u[key][1]
                continue
            t = time.time()
            r = tr.solve(tr.interpolate_from(prev, s["uz"]), s["x0"], s["v0"], c, c)
            nodes, dense = peak_torque(tr, r["z"])
            r["max_abs_torque_nodes"], r["max_abs_torque"] = nodes, dense
            m = mesh_record(tr, r, time.time() - t, build_u)
            log(f"t0={s['t0']} unconstrained K={K}: {m['value']:.13g} t_f {m['t_f']:.8f} T {m['T']:.8f} "
                f"{m['status']} gmax {m['gmax']:.1e} peak|F| {dense:.6f} {m['seconds']:.1f}s (build {build_u:.0f}s)")
            s["umeshes"].append(m); s["uz"] = r["z"]
            done_u[key] = (m, r["z"])
        tr.solver = None           # free the unconstrained solver before the bounded one is built
        newb, raw = {}, None
        for tau in sorted({s["tau"] for s in st}, reverse=True):
            t = time.time()
            trb = TorqueBounded.of(tr, tau, FINE_OPTIONS, raw=raw)
            raw = trb.raw
            build = time.time() - t
            for s in [s for s in st if s["tau"] == tau]:
                t = time.time()
                r = trb.solve(trb.interpolate_from(prevb[tau], s["bz"]), s["x0"], s["v0"], c, c)
                m = mesh_record(trb, r, time.time() - t, build)
                arcs = "; ".join(f"j{a['joint']} {a['bound']} s=[{a['s_first']:.4f},{a['s_last']:.4f}] "
                                 f"n={a['nodes']} lam={a['multiplier_sum']:.4g}" for a in r["torque_arcs"])
                log(f"t0={s['t0']} tau={tau} K={K}: {m['value']:.13g} t_f {m['t_f']:.8f} T {m['T']:.8f} "
                    f"{m['status']} it {m['iters']} gmax {m['gmax']:.1e} max|F| nodes {m['max_abs_torque_nodes']:.8f} "
                    f"dense {m['max_abs_torque']:.8f} {m['seconds']:.1f}s (build {build:.0f}s) {arcs}")
                prevm = s["bmeshes"][-1] if s["bmeshes"] else None
                if prevm is not None:
                    dtf = abs((m["t_f"] - prevm["t_f"] + P / 2) % P - P / 2)
                    if dtf > 1e-3 or abs(m["T"] - prevm["T"]) > 1e-3:
                        log("  WARNING: moved away from the previous mesh's optimum")
                s["bmeshes"].append(m); s["bz"] = r["z"]
            trb.solver = None
            newb[tau] = trb
        raw = None
        for trb in newb.values():
            trb.raw = None
        prev, prevb = tr, newb
    return st


ABOUT = ("Reference optima of torque-optimal gait transitions of gaitspline's three-link perfect-fluid swimmer "
         "(three_link_perfect, specs/gaits/three_link.toml, forward -> turning, c_factor 1: the default time "
         "penalty, the turning gait's period-mean |F|^2) with a bound on every joint torque, |F_i(t)| <= "
         "torque_limit, computed independently of gaitspline's solver by tools/reference/torque_bounded.py "
         "(Python, CasADi, IPOPT) with the machinery of tools/reference/atlas.py (see the about field of "
         "tests/data/atlas/three_link.json). F = M(x) xddot + C(x, xdot), C_k = (d_i M_kj - 1/2 d_k M_ij) "
         "xdot^i xdot^j, the torque of the torque cost J = int |F|^2 dt (identity actuator cometric); value = "
         "J + c T. The bound is imposed as NLP inequality constraints -torque_limit <= F_i <= torque_limit for every joint "
         "at every Gauss-Legendre collocation point (degree 5; the points where the control xddot is a "
         "variable) and at both ends of every collocation interval (x, v of the interval's polynomial, xddot = "
         "its time derivative; one-sided, so both limits at interior boundaries; the unconstrained optima have "
         "their peak torque at t = 0 or t = T); max_abs_torque_nodes is the maximum over these points, max_abs_torque the maximum of the torque of the "
         "polynomial solution sampled 41 times per interval (it may exceed the limit between nodes by the "
         "interpolation error). Multistart as the atlas (K = 10, 6 target phases x 3 durations plus seeds: the "
         "unconstrained optima of the case and the bounded optima of the nearest case), K = 20 re-solve of every "
         "optimum within 10 % with IPOPT's monotone barrier, mu_init 1e-7, bound_push = bound_frac = 1e-9; the "
         "best optimum then re-solved on finer meshes (warm start from the previous mesh interpolated); best is "
         "from the finest mesh, refinement_error = |V_K - V_2K| / V_2K of the two finest meshes, meshes lists "
         "every mesh (K = 10 and 20 from the multistart). torque_arcs: maximal runs of consecutive sample "
         "points (collocation points and interval ends, in time order) with |F_i| >= torque_limit (1 - 1e-6), per joint and sign, s in normalised time [0, 1], t = T s "
         "from the start of the transition, multiplier_sum the sum of IPOPT's multipliers there in units of "
         "J + c T per unit torque (so -dV/dtorque_limit ~ the sum of |multiplier_sum|). unconstrained: the same "
         "case without the bound (same machinery, same meshes). t0 in periods of the forward gait; t_f (phase "
         "on the turning gait, mod its period) and T in time units (all gaits have period 1).")


def cmd_peak(args):
    known = [(t, None) for t in args.t0]
    for t0 in args.t0:
        u = unconstrained(t0, known)
        b = u["best"]
        print(f"t0={t0}: unconstrained {b['value']:.13g} t_f {b['t_f']:.8f} T {b['T']:.8f} peak|F| nodes "
              f"{b['max_abs_torque_nodes']:.6f} dense {b['max_abs_torque']:.6f} ({u['seconds']:.0f} s)", flush=True)


def cmd_run(args):
    cases = []
    for s in args.case:
        t0, tau = (float(x) for x in s.split(":"))
        cases.append((t0, tau))
    known = cases + [(t0, None) for t0, _ in cases]
    solved = []
    for t0, tau in cases:
        u = unconstrained(t0, known)
        b = bounded(t0, tau, known)
        ub, bb = u["best"], b["best"]
        print(f"t0={t0} tau={tau}: unconstrained {ub['value']:.13g} (peak |F| {ub['max_abs_torque']:.6f}) "
              f"bounded {bb['value']:.13g} t_f {bb['t_f']:.8f} T {bb['T']:.8f} max|F| {bb['max_abs_torque']:.8f} "
              f"ref(10->20) {b['refinement_error']:.1e} ({u['seconds']:.0f}+{b['seconds']:.0f} s, "
              f"{b['converged_starts']}/{b['starts']} starts)", flush=True)
        solved.append((t0, tau, u, b))
    Ks = sorted(set(args.K))
    st = refine(solved, Ks, log=lambda s: print(s, flush=True))
    out = []
    for (t0, tau, u, b), s in zip(solved, st):
        def mesh20(r, res):
            bb = r["best"]
            m10 = {"K": atlas.K_COARSE, "value": bb["coarse_value"]}
            m20 = {"K": 2 * atlas.K_COARSE, **{k: bb[k] for k in bb if k != "coarse_value"}}
            return [m10, m20] + res
        bm, um = mesh20(b, s["bmeshes"]), mesh20(u, s["umeshes"])
        fin, pre = bm[-1], bm[-2]
        ufin, upre = um[-1], um[-2]
        best = {k: fin[k] for k in ("value", "t_f", "T", "J", "max_abs_torque_nodes", "max_abs_torque",
                                    "torque_arcs", "torque_multiplier_sum")}
        out.append({
            "id": case_id(t0, tau), **{k: PROBLEM[k] for k in ("system", "gaits", "from", "to", "cost", "c_factor")},
            "t0": t0, "time_penalty": b["time_penalty"], "torque_limit": tau, "joint_limit": None,
            "best": best, "refinement_error": abs(fin["value"] - pre["value"]) / abs(fin["value"]), "K": fin["K"],
            "meshes": bm,
            "optima": [{k: o[k] for k in ("t_f", "T", "value", "max_abs_torque", "torque_arcs")} for o in b["optima"]],
            "starts": b["starts"], "converged_starts": b["converged_starts"],
            "binding": u["best"]["max_abs_torque"] > tau,
            "relative_increase": (fin["value"] - ufin["value"]) / abs(ufin["value"]),
            "unconstrained": {"best": {k: ufin[k] for k in ("value", "t_f", "T", "J", "max_abs_torque_nodes",
                                                             "max_abs_torque")},
                              "refinement_error": abs(ufin["value"] - upre["value"]) / abs(ufin["value"]),
                              "K": ufin["K"], "meshes": um,
                              "optima": [{k: o[k] for k in ("t_f", "T", "value", "max_abs_torque")}
                                         for o in u["optima"]],
                              "starts": u["starts"], "converged_starts": u["converged_starts"]},
            "seconds": {"unconstrained": u["seconds"], "bounded": b["seconds"]},
        })
    cmd = ("python tools/reference/torque_bounded.py run " + " ".join(f"--case {c}" for c in args.case)
           + " --K " + " ".join(str(k) for k in Ks))
    if os.path.abspath(args.out) != OUT:
        cmd += " --out " + os.path.relpath(os.path.abspath(args.out), ROOT)
    doc = {"about": ABOUT, "generator": "tools/reference/torque_bounded.py", "command": cmd,
           "versions": atlas.versions(), "cases": out}
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out + ".tmp", "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(args.out + ".tmp", args.out)
    print(args.out, len(out))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("peak")
    r.add_argument("--t0", type=float, nargs="+", required=True)
    r = sub.add_parser("run")
    r.add_argument("--case", action="append", required=True, help="t0:tau, e.g. 0.5:0.02 (repeatable)")
    r.add_argument("--K", type=int, nargs="+", default=[40, 80], help="meshes finer than K = 20")
    r.add_argument("--out", default=OUT)
    a = ap.parse_args()
    {"peak": cmd_peak, "run": cmd_run}[a.cmd](a)
