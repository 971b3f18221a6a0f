"""Reference optima of acceleration-optimal transitions with a bound on the metric norm of the covariant
acceleration, g(a(t), a(t)) <= A^2: tests/data/constrained/three_link_acceleration_bounded.json.

    python tools/reference/acceleration_bounded.py peak --t0 0.5 0.25     # unconstrained optimum, peak sqrt(g(a,a))
    python tools/reference/acceleration_bounded.py stage1 --case 0.5:x0.85   # multistarts only (cached)
    python tools/reference/acceleration_bounded.py run --case 0.5:x0.85 --case 0.25:x0.85 [--K 40 80] [--out FILE]

A case is t0:A (A absolute) or t0:xF (A = F times the peak sqrt(g(a,a)) of the case's unconstrained K = 20
optimum over the constrained sample points, see below).

Three-link perfect fluid (three_link_perfect), specs/gaits/three_link.toml, forward -> turning, acceleration
cost J = int g(a, a) dt, c_factor 1 (the default time penalty), no joint limits (the spec's +-2.5 do not bind).
a = xddot + M^-1 C(x, v) (C_k = (d_i M_kj - 1/2 d_k M_ij) v^i v^j), g = M: exactly ocp.integrands' acceleration
integrand, which is also the function bounded.  The bound is one scalar NLP inequality row per sample point,
g(a, a) / G_SCALE <= A^2 / G_SCALE, at every collocation point (the d Gauss-Legendre points of each interval,
where the control xddot is a variable) and at both ends of every interval (x, v of the interval's degree-d
polynomial, xddot = its derivative dv/dt; one-sided values, so at interior interval boundaries both the left
and the right limit) -- the structure of torque_bounded.py, of which this is a copy.  Between these points
g(a, a) of the polynomial solution may exceed A^2 by the interpolation error, so it is sampled densely
(41 points per interval) and reported.

Per case, with atlas.py's transcriptions and multistart.py (K = 10 starts, K = 20 re-solve): the unconstrained
multistart (seeds: the nearest solved t0), then the bounded one (same starts plus the unconstrained optima and
the bounded optima of the nearest cached case as seeds; the K = 20 re-solve with IPOPT's monotone barrier,
mu_init 1e-7, bound_push = bound_frac = 1e-9, constrained.py's FINE_OPTIONS).  Then the best optimum (bounded
and unconstrained) is re-solved on each mesh of --K (default 40 80), warm-started from the previous mesh's
optimum interpolated onto the finer mesh; refinement_error is |V_K - V_2K| / V_2K of the two finest meshes.
Stage-1 results (K = 10, 20) are cached per case in $GSREF_ACCEL_CACHE (default
/work/scratch-ref/cache-accel), with the optima's z.  constrained.py is imported only for FINE_OPTIONS.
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
CACHE = os.environ.get("GSREF_ACCEL_CACHE", "/work/scratch-ref/cache-accel")
OUT = os.path.join(ROOT, "tests", "data", "constrained", "three_link_acceleration_bounded.json")
PROBLEM = {"system": "three_link_perfect", "gaits": "specs/gaits/three_link.toml", "from": "forward",
           "to": "turning", "cost": "acceleration", "c_factor": 1}
G_SCALE = 1.0          # the NLP's bound rows are g(a, a) / G_SCALE <= A^2 / G_SCALE (set in setup(): the time penalty)
ACTIVE_RTOL = 1e-6     # a point is active when sqrt(g(a, a)) >= A (1 - ACTIVE_RTOL)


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
    supplies lbg/ubg (0 for the transcription's equalities, (-inf, A^2 / G_SCALE] for the rows
    g(a, a) / G_SCALE) and returns, as "g", the constraint violation (equality residuals, and
    max(0, g(a, a) - A^2) / G_SCALE for the bound rows), which solve() reports as gmax.  The last
    solution's multipliers of the bound rows are kept."""

    def __init__(self, S, ng0, nG, A):
        self.S, self.ng0, self.nG, self.A = S, ng0, nG, A
        self.lbg = np.concatenate([np.zeros(ng0), -np.inf * np.ones(nG)])
        self.ubg = np.concatenate([np.zeros(ng0), A ** 2 / G_SCALE * np.ones(nG)])
        self.last = None

    def __call__(self, **kw):
        kw["lbg"], kw["ubg"] = self.lbg, self.ubg
        sol = self.S(**kw)
        g = np.array(sol["g"]).ravel()
        Gs = g[self.ng0:] * G_SCALE
        viol = np.concatenate([g[:self.ng0], np.maximum(0.0, Gs - self.A ** 2) / G_SCALE])
        self.last = {"lam_g": np.array(sol["lam_g"]).ravel()[self.ng0:], "Gs": Gs}
        out = dict(sol)
        out["g"] = ca.DM(viol)
        return out

    def stats(self):
        return self.S.stats()


def gaa_function(geom):
    """g(a, a)(r, v, w), a = w + M^-1 C(r, v): exactly the integrand of ocp.py's acceleration cost."""
    return ocp.integrands(geom, "acceleration")


class AccelerationBounded(ocp.Transcription):
    """A copy of a spline Transcription with g(a, a) <= A^2 at every collocation point and at both ends of
    every interval (own IPOPT solver)."""

    @classmethod
    def of(cls, tr, A, ipopt_options=None, raw=None):
        """raw: the IPOPT solver of another AccelerationBounded of the same tr and options (the bound is
        only in ubg, so one solver serves every A)."""
        t = copy.copy(tr)
        t.__class__ = cls
        t.Amax = float(A)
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
        t.Gfun = gaa_function(tr.geom)
        Gc = t.Gfun.map(K * d)(Xc[:n, :], Xc[n:, :], Us)          # 1 x K d, column = collocation point
        # both ends of every interval: x, v of the interval's polynomial, xddot = its derivative dv/dt
        Le = ca.DM(ocp.lagrange_matrix(tr.tau, [0.0, 1.0]).T)        # (d+1) x 2
        De = ca.DM(lagrange_deriv_matrix(tr.tau, [0.0, 1.0]).T * K)  # d/ds
        xe, ve, we = [], [], []
        for k in range(K):
            Xk = Xs[:, k * (d + 1):(k + 1) * (d + 1)]
            xe.append(ca.mtimes(Xk[:n, :], Le))
            ve.append(ca.mtimes(Xk[n:, :], Le))
            we.append(ca.mtimes(Xk[n:, :], De) / T)
        Ge = t.Gfun.map(2 * K)(ca.horzcat(*xe), ca.horzcat(*ve), ca.horzcat(*we))   # 1 x 2K
        _, tu = tr.times()
        t.G_s = np.concatenate([tu, np.ravel([[k / K, (k + 1) / K] for k in range(K)])])
        t.G_order = np.argsort(t.G_s, kind="stable")
        g = ca.vertcat(nlp["g"], ca.vec(ca.horzcat(Gc, Ge)) / G_SCALE)
        opts = dict(tr._opts)
        if ipopt_options:
            opts.update(ipopt_options)
        t._nlp = {"x": z, "p": nlp["p"], "f": nlp["f"], "g": g}
        t._opts = opts
        if raw is None:
            raw = ca.nlpsol("S", "ipopt", t._nlp, opts)
        t.raw = raw
        t.solver = _BoundedSolver(raw, tr.ng, K * d + 2 * K, t.Amax)
        return t

    def solve(self, z0, x0, v0, c, scale, fix=False):
        res = super().solve(z0, x0, v0, c, scale, fix=fix)
        last = self.solver.last
        o = self.G_order                                          # sample points in time order
        Gs = last["Gs"][o]
        lam = last["lam_g"][o] * scale / G_SCALE                  # per unit g(a, a), units of J + cT
        s = self.G_s[o]
        res["max_acceleration_norm_nodes"] = float(np.sqrt(max(Gs.max(), 0.0)))
        res["max_acceleration_norm_collocation"] = float(np.sqrt(max(Gs[s != np.round(s * self.K) / self.K].max(), 0.0)))
        res["acceleration_norm_ends"] = [float(np.sqrt(max(Gs[0], 0.0))), float(np.sqrt(max(Gs[-1], 0.0)))]
        res["max_acceleration_norm"] = self.max_acceleration_norm(res["z"])
        res["acceleration_arcs"] = self.arcs(Gs, lam, res["T"])
        res["acceleration_multiplier_sum"] = float(lam.sum())
        return res

    def max_acceleration_norm(self, z, per=40):
        return float(np.sqrt(max(dense_gaa(self, z, per)[1].max(), 0.0)))

    def arcs(self, Gs, lam, T):
        """Maximal runs of consecutive sample points (collocation points and interval ends, in time order)
        where sqrt(g(a, a)) >= A (1 - ACTIVE_RTOL): s of the first and last active point, their physical
        times, the number of active points and the sum of the multipliers (IPOPT's lam_g of the rows,
        converted to units of J + cT per unit of g(a, a), >= 0; so -dV/d(A^2) ~ multiplier_sum and
        -dV/dA ~ 2 A multiplier_sum)."""
        tu = self.G_s[self.G_order]
        act = np.sqrt(np.maximum(Gs, 0.0)) >= self.Amax * (1 - ACTIVE_RTOL)
        out = []
        m = 0
        while m < len(tu):
            if not act[m]:
                m += 1
                continue
            m1 = m
            while m1 + 1 < len(tu) and act[m1 + 1]:
                m1 += 1
            out.append({"s_first": float(tu[m]), "s_last": float(tu[m1]),
                        "t_first": float(T * tu[m]), "t_last": float(T * tu[m1]),
                        "nodes": m1 - m + 1, "multiplier_sum": float(lam[m:m1 + 1].sum())})
            m = m1 + 1
        return out


def dense_gaa(tr, z, per=40):
    """s (normalised time) and g(a, a) of the polynomial solution, per + 1 points per interval."""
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
    G = gaa_function(tr.geom) if not hasattr(tr, "Gfun") else tr.Gfun
    Gd = np.array(G.map(xs.shape[1])(xs, vs, ws)).ravel()
    return np.concatenate(ss), Gd


def peak_acceleration(tr, z):
    """max sqrt(g(a, a)) of a solution of an (unbounded) transcription: (at the collocation points and
    both ends of every interval -- the points where the bound is imposed --, dense 41 per interval)."""
    tf, T, X, U = tr.unpack(z)
    G = gaa_function(tr.geom)
    Xc = X[:, tr.colcols]
    Gn = np.array(G.map(Xc.shape[1])(Xc[:tr.n], Xc[tr.n:], U)).ravel()
    s, Gd = dense_gaa(tr, z)
    ends = np.isclose(s * tr.K, np.round(s * tr.K), atol=1e-12, rtol=0)
    nodes = max(Gn.max(), Gd[ends].max())
    return float(np.sqrt(max(nodes, 0.0))), float(np.sqrt(max(Gd.max(), 0.0)))


# ---- cases -------------------------------------------------------------------------------------------
def case_id(t0, A):
    p = PROBLEM
    return (f"{p['system']}:{p['from']}->{p['to']}:{p['cost']}:c{p['c_factor']:g}:t0={t0:.4f}"
            + ("" if A is None else f":acceleration_limit={A:.8g}"))


def cache_path(t0, A):
    safe = case_id(t0, A).replace(":", "_").replace(">", "").replace("=", "")
    return os.path.join(CACHE, safe + ".json")


def load(t0, A):
    p = cache_path(t0, A)
    return json.load(open(p)) if os.path.exists(p) else None


def save(t0, A, r):
    os.makedirs(CACHE, exist_ok=True)
    p = cache_path(t0, A)
    with open(p + ".tmp", "w") as f:
        json.dump(r, f)
    os.replace(p + ".tmp", p)


def nearest(t0, A, keys):
    """optima (t_f, T) of the nearest cached result (bounded if A is given, else unconstrained) among
    keys = [(t0, A)] candidates; distance |dt0| on the circle + |dA|."""
    best_d, seeds = None, []
    for (t1, A1) in keys:
        if (t1, A1) == (t0, A) or (A is None) != (A1 is None):
            continue
        r = load(t1, A1)
        if r is None:
            continue
        dd = abs(t1 - t0)
        dd = min(dd, 1 - dd) + (0.0 if A is None else abs(A1 - A))
        if best_d is None or dd < best_d:
            best_d, seeds = dd, [(o["t_f"], o["T"]) for o in r["optima"]][:3]
    return seeds


def setup():
    global G_SCALE
    p = PROBLEM
    gs = gaitmod.load_gaits(os.path.join(ROOT, p["gaits"]))
    c = atlas.default_c(p["system"], p["cost"], p["gaits"], p["to"]) * p["c_factor"]
    G_SCALE = atlas.default_c(p["system"], p["cost"], p["gaits"], p["to"])   # period-mean g(a, a) of the target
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
        nodes, dense = peak_acceleration(fi, q["z"])
        return {"coarse_value": q["coarse_value"], "max_acceleration_norm_nodes": nodes,
                "max_acceleration_norm": dense}
    t = time.time()
    r = multistart.solve_case(co, fi, cur, t0 * cur.period, c, c, PROBLEM["cost"], PROBLEM["c_factor"],
                              seeds=nearest(t0, None, known), detail=detail)
    r["seconds"] = time.time() - t
    r["time_penalty"] = c
    r["z20"] = keep["z"].tolist()
    save(t0, None, r)
    return r


_bounded = {}


def bounded_pair(A):
    if A not in _bounded:
        cur, c, co, fi = setup()
        t = time.time()
        other = next(iter(_bounded.values()), None)
        _bounded[A] = (AccelerationBounded.of(co, A, raw=other and other[0].raw),
                       AccelerationBounded.of(fi, A, FINE_OPTIONS, raw=other and other[1].raw), time.time() - t)
    return _bounded[A]


DETAIL_KEYS = ("max_acceleration_norm_nodes", "max_acceleration_norm", "acceleration_arcs",
               "acceleration_norm_ends", "acceleration_multiplier_sum")


def bounded(t0, A, known):
    r = load(t0, A)
    if r is not None:
        return r
    u = unconstrained(t0, known)
    cur, c, co, fi = setup()
    col, fil, _ = bounded_pair(A)
    keep = {}

    def detail(q):
        keep.setdefault("z", q["z"])
        return {"coarse_value": q["coarse_value"], **{k: q[k] for k in DETAIL_KEYS}}
    seeds = [(o["t_f"], o["T"]) for o in u["optima"]][:3] + nearest(t0, A, known)
    t = time.time()
    r = multistart.solve_case(col, fil, cur, t0 * cur.period, c, c, PROBLEM["cost"], PROBLEM["c_factor"],
                              seeds=seeds, detail=detail)
    r["seconds"] = time.time() - t
    r["time_penalty"] = c
    r["key"] = [t0, A]
    if r["best"] is not None:
        r["z20"] = keep["z"].tolist()
    save(t0, A, r)
    return r


def mesh_record(tr, r, seconds, build):
    m = {"K": tr.K, "value": r["value"], "t_f": r["t_f"], "T": r["T"], "J": r["J"],
         "status": r["status"], "iters": r["iters"], "gmax": r["gmax"], "seconds": seconds, "build_seconds": build}
    for k in DETAIL_KEYS:
        if k in r:
            m[k] = r[k]
    return m


def refine(cases, Ks, log):
    """Re-solve each case's best bounded and unconstrained optimum on every K of Ks (warm starts)."""
    cur, c, co, fi = setup()
    st = []
    for t0, A, u, b in cases:
        x0 = np.asarray(cur.eval(t0 * cur.period)).ravel()
        v0 = np.asarray(cur.eval(t0 * cur.period, 1)).ravel()
        st.append({"t0": t0, "A": A, "x0": x0, "v0": v0, "uz": np.array(u["z20"]), "bz": np.array(b["z20"]),
                   "umeshes": [], "bmeshes": []})
    prev, prevb = fi, {A: bounded_pair(A)[1] for A in {s["A"] for s in st}}
    P = fi.target.period
    for K in Ks:
        t = time.time()
        g = gaitmod.load_gaits(os.path.join(ROOT, PROBLEM["gaits"]))[PROBLEM["to"]]
        tr = ocp.Transcription(atlas.geom(PROBLEM["system"]), PROBLEM["cost"], g, K=K, d=atlas.DEGREE, tol=1e-11,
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
            nodes, dense = peak_acceleration(tr, r["z"])
            r["max_acceleration_norm_nodes"], r["max_acceleration_norm"] = nodes, dense
            m = mesh_record(tr, r, time.time() - t, build_u)
            log(f"t0={s['t0']} unconstrained K={K}: {m['value']:.13g} t_f {m['t_f']:.8f} T {m['T']:.8f} "
                f"{m['status']} gmax {m['gmax']:.1e} peak|a| nodes {nodes:.8f} dense {dense:.8f} "
                f"{m['seconds']:.1f}s (build {build_u:.0f}s)")
            s["umeshes"].append(m); s["uz"] = r["z"]
            done_u[key] = (m, r["z"])
        tr.solver = None           # free the unconstrained solver before the bounded one is built
        newb, raw = {}, None
        for A in sorted({s["A"] for s in st}, reverse=True):
            t = time.time()
            trb = AccelerationBounded.of(tr, A, FINE_OPTIONS, raw=raw)
            raw = trb.raw
            build = time.time() - t
            for s in [s for s in st if s["A"] == A]:
                t = time.time()
                r = trb.solve(trb.interpolate_from(prevb[A], s["bz"]), s["x0"], s["v0"], c, c)
                m = mesh_record(trb, r, time.time() - t, build)
                arcs = "; ".join(f"s=[{a['s_first']:.4f},{a['s_last']:.4f}] n={a['nodes']} "
                                 f"lam={a['multiplier_sum']:.4g}" for a in r["acceleration_arcs"])
                log(f"t0={s['t0']} A={A:.8g} K={K}: {m['value']:.13g} t_f {m['t_f']:.8f} T {m['T']:.8f} "
                    f"{m['status']} it {m['iters']} gmax {m['gmax']:.1e} max|a| nodes "
                    f"{m['max_acceleration_norm_nodes']:.8f} dense {m['max_acceleration_norm']:.8f} "
                    f"{m['seconds']:.1f}s (build {build:.0f}s) {arcs}")
                prevm = s["bmeshes"][-1] if s["bmeshes"] else None
                if prevm is not None:
                    dtf = abs((m["t_f"] - prevm["t_f"] + P / 2) % P - P / 2)
                    if dtf > 1e-3 or abs(m["T"] - prevm["T"]) > 1e-3:
                        log("  WARNING: moved away from the previous mesh's optimum")
                s["bmeshes"].append(m); s["bz"] = r["z"]
            trb.solver = None
            newb[A] = trb
        raw = None
        for trb in newb.values():
            trb.raw = None
        prev, prevb = tr, newb
    return st


ABOUT = ("Reference optima of acceleration-optimal gait transitions of gaitspline's three-link perfect-fluid "
         "swimmer (three_link_perfect, specs/gaits/three_link.toml, forward -> turning, c_factor 1: the default "
         "time penalty, the turning gait's period-mean g(a,a)) with a bound on the metric norm of the covariant "
         "acceleration, g(a(t), a(t)) <= acceleration_limit^2, computed independently of gaitspline's solver by "
         "tools/reference/acceleration_bounded.py (Python, CasADi, IPOPT) with the machinery of "
         "tools/reference/atlas.py (see the about field of tests/data/atlas/three_link.json). a = xddot + "
         "M^-1 C(x, xdot), C_k = (d_i M_kj - 1/2 d_k M_ij) xdot^i xdot^j, g = M (the mass metric), the integrand "
         "of the acceleration cost J = int g(a,a) dt; value = J + c T. No joint limits (joint_limit null; the "
         "spec's +-2.5 do not bind). The bound is imposed as one scalar NLP inequality g(a,a) <= "
         "acceleration_limit^2 at every Gauss-Legendre collocation point (degree 5; the points where the "
         "control xddot is a variable) and at both ends of every collocation interval (x, v of the interval's "
         "polynomial, xddot = its time derivative; one-sided, so both limits at interior boundaries). "
         "acceleration_limit = acceleration_limit_fraction x unconstrained_peak_acceleration_norm, the latter "
         "the maximum of sqrt(g(a,a)) of the case's unconstrained K = 20 optimum over the same points "
         "(collocation points and interval ends). max_acceleration_norm_nodes is the maximum of sqrt(g(a,a)) "
         "over the constrained points, max_acceleration_norm the maximum of the polynomial solution sampled 41 "
         "times per interval (it may exceed the limit between nodes by the interpolation error). Multistart as "
         "the atlas (K = 10, 6 target phases x 3 durations plus seeds: the unconstrained optima of the case and "
         "the bounded optima of the nearest cached case), K = 20 re-solve of every optimum within 10 % with "
         "IPOPT's monotone barrier, mu_init 1e-7, bound_push = bound_frac = 1e-9; the best optimum then "
         "re-solved on finer meshes (warm start from the previous mesh interpolated); best is from the finest "
         "mesh, refinement_error = |V_K - V_2K| / V_2K of the two finest meshes, meshes lists every mesh (K = 10 "
         "and 20 from the multistart). acceleration_arcs: maximal runs of consecutive sample points "
         "(collocation points and interval ends, in time order) with sqrt(g(a,a)) >= acceleration_limit "
         "(1 - 1e-6), s in normalised time [0, 1], t = T s from the start of the transition, multiplier_sum the "
         "sum of IPOPT's multipliers there in units of J + c T per unit of g(a,a) (so -dV/d(acceleration_limit^2) "
         "~ the sum of multiplier_sum, -dV/dacceleration_limit ~ 2 acceleration_limit times it). "
         "unconstrained: the same case without the bound (same machinery, same meshes). t0 in periods of the "
         "forward gait; t_f (phase on the turning gait, mod its period) and T in time units (all gaits have "
         "period 1).")


def cmd_peak(args):
    known = [(t, None) for t in args.t0]
    for t0 in args.t0:
        u = unconstrained(t0, known)
        b = u["best"]
        print(f"t0={t0}: unconstrained {b['value']:.13g} t_f {b['t_f']:.8f} T {b['T']:.8f} peak sqrt(g(a,a)) nodes "
              f"{b['max_acceleration_norm_nodes']:.8f} dense {b['max_acceleration_norm']:.8f} "
              f"({u['seconds']:.0f} s)", flush=True)


def parse_cases(specs):
    """[(t0, A, fraction or None, spec)]; t0:xF means A = F x the unconstrained peak (solved if needed)."""
    out = []
    t0s = [float(s.split(":")[0]) for s in specs]
    known_u = [(t, None) for t in t0s]
    for s in specs:
        a, b = s.split(":")
        t0 = float(a)
        if b.startswith("x"):
            frac = float(b[1:])
            u = unconstrained(t0, known_u)
            A = frac * u["best"]["max_acceleration_norm_nodes"]
        else:
            frac, A = None, float(b)
        out.append((t0, A, frac, s))
    return out


def cmd_stage1(args):
    cases = parse_cases(args.case)
    known = [(t0, A) for t0, A, _, _ in cases] + [(t0, None) for t0, _, _, _ in cases] + known_cached()
    for t0, A, frac, _ in cases:
        u = unconstrained(t0, known)
        b = bounded(t0, A, known)
        report(t0, A, u, b)


def known_cached():
    """(t0, A) of every bounded case in the cache (candidates for seeds)."""
    out = []
    if os.path.isdir(CACHE):
        for f in os.listdir(CACHE):
            if "acceleration_limit" in f and f.endswith(".json"):
                r = json.load(open(os.path.join(CACHE, f)))
                if "key" in r:
                    out.append(tuple(r["key"]))
    return out


def report(t0, A, u, b):
    ub, bb = u["best"], b["best"]
    print(f"t0={t0} A={A:.8g}: unconstrained {ub['value']:.13g} (peak nodes {ub['max_acceleration_norm_nodes']:.8f}) "
          f"bounded {bb['value']:.13g} t_f {bb['t_f']:.8f} T {bb['T']:.8f} max|a| nodes "
          f"{bb['max_acceleration_norm_nodes']:.8f} dense {bb['max_acceleration_norm']:.8f} "
          f"ref(10->20) {b['refinement_error']:.1e} ({u['seconds']:.0f}+{b['seconds']:.0f} s, "
          f"{b['converged_starts']}/{b['starts']} starts) arcs {bb['acceleration_arcs']}", flush=True)


def cmd_run(args):
    cases = parse_cases(args.case)
    known = [(t0, A) for t0, A, _, _ in cases] + [(t0, None) for t0, _, _, _ in cases]
    solved = []
    for t0, A, frac, _ in cases:
        u = unconstrained(t0, known)
        b = bounded(t0, A, known)
        report(t0, A, u, b)
        solved.append((t0, A, u, b))
    Ks = sorted(set(args.K))
    st = refine(solved, Ks, log=lambda s: print(s, flush=True))
    out = []
    for (t0, A, u, b), s, (_, _, frac, _) in zip(solved, st, cases):
        def mesh20(r, res):
            bb = r["best"]
            m10 = {"K": atlas.K_COARSE, "value": bb["coarse_value"]}
            m20 = {"K": 2 * atlas.K_COARSE, **{k: bb[k] for k in bb if k != "coarse_value"}}
            return [m10, m20] + res
        bm, um = mesh20(b, s["bmeshes"]), mesh20(u, s["umeshes"])
        fin, pre = bm[-1], bm[-2]
        ufin, upre = um[-1], um[-2]
        best = {k: fin[k] for k in ("value", "t_f", "T", "J", "max_acceleration_norm_nodes", "max_acceleration_norm",
                                    "acceleration_arcs", "acceleration_multiplier_sum")}
        out.append({
            "id": case_id(t0, A), **{k: PROBLEM[k] for k in ("system", "gaits", "from", "to", "cost", "c_factor")},
            "t0": t0, "time_penalty": b["time_penalty"], "acceleration_limit": A,
            "acceleration_limit_fraction": frac,
            "unconstrained_peak_acceleration_norm": u["best"]["max_acceleration_norm_nodes"],
            "unconstrained_peak_acceleration_norm_dense": u["best"]["max_acceleration_norm"],
            "joint_limit": None,
            "best": best, "refinement_error": abs(fin["value"] - pre["value"]) / abs(fin["value"]), "K": fin["K"],
            "meshes": bm,
            "optima": [{k: o[k] for k in ("t_f", "T", "value", "max_acceleration_norm", "acceleration_arcs")}
                       for o in b["optima"]],
            "starts": b["starts"], "converged_starts": b["converged_starts"],
            "binding": u["best"]["max_acceleration_norm"] > A,
            "relative_increase": (fin["value"] - ufin["value"]) / abs(ufin["value"]),
            "unconstrained": {"best": {k: ufin[k] for k in ("value", "t_f", "T", "J", "max_acceleration_norm_nodes",
                                                             "max_acceleration_norm")},
                              "refinement_error": abs(ufin["value"] - upre["value"]) / abs(ufin["value"]),
                              "K": ufin["K"], "meshes": um,
                              "optima": [{k: o[k] for k in ("t_f", "T", "value", "max_acceleration_norm")}
                                         for o in u["optima"]],
                              "starts": u["starts"], "converged_starts": u["converged_starts"]},
            "seconds": {"unconstrained": u["seconds"], "bounded": b["seconds"]},
        })
    cmd = ("python tools/reference/acceleration_bounded.py run " + " ".join(f"--case {c}" for c in args.case)
           + " --K " + " ".join(str(k) for k in Ks))
    if os.path.abspath(args.out) != OUT:
        cmd += " --out " + os.path.relpath(os.path.abspath(args.out), ROOT)
    doc = {"about": ABOUT, "generator": "tools/reference/acceleration_bounded.py", "command": cmd,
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
    for name in ("stage1", "run"):
        r = sub.add_parser(name)
        r.add_argument("--case", action="append", required=True,
                       help="t0:A or t0:xF (A = F x unconstrained peak), e.g. 0.5:x0.85 (repeatable)")
        if name == "run":
            r.add_argument("--K", type=int, nargs="+", default=[40, 80], help="meshes finer than K = 20")
            r.add_argument("--out", default=OUT)
    a = ap.parse_args()
    {"peak": cmd_peak, "stage1": cmd_stage1, "run": cmd_run}[a.cmd](a)
