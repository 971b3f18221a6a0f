"""Independent evaluation (no optimization) of a transition that gaitspline reports, with this tool's own
geometry: boundary errors against the gaits, max |alpha|, and J + cT of the torque cost by quadrature of
F = M(x) xddot + C(x, xdot) over the samples (xddot from the sampled rdot three ways).

Written for one case, the six-link perfect-fluid torque transition from t0 = 1/6 (forward -> turning, gaits
specs/gaits/six_link.toml), whose constrained answer is a basin the reference's multistart did not find
(tests/data/constrained/README.md, "Six-link"). Input: the JSON of

    gaitspline transition --system six_link_perfect --cost torque --start-phase 0.16666666666666666 \
        --samples 2001 --json > t6.json
    python tools/reference/evaluate_trajectory.py t6.json

(the reported answer is its `constrained` object; the time penalty and the claimed value are read from it).
"""
import json, os, sys
import numpy as np
import casadi as ca


def simpson(y, x):
    """composite Simpson for (possibly non-uniform) x; odd number of points expected."""
    y = np.asarray(y, float); x = np.asarray(x, float); n = len(x) - 1
    assert n % 2 == 0
    h0 = x[1:-1:2] - x[0:-2:2]; h1 = x[2::2] - x[1:-1:2]; hs = h0 + h1
    return float(np.sum(hs / 6 * ((2 - h1 / h0) * y[0:-2:2] + hs * hs / (h0 * h1) * y[1:-1:2] + (2 - h0 / h1) * y[2::2])))


def spline_deriv(t, Y):
    """derivative at the knots of the not-a-knot cubic spline interpolant of Y(t) (dense solve for slopes)."""
    n = len(t); h = np.diff(t); A = np.zeros((n, n)); B = np.zeros((n,) + Y.shape[1:])
    dY = np.diff(Y, axis=0) / h[:, None]
    for i in range(1, n - 1):
        A[i, i - 1] = h[i]; A[i, i] = 2 * (h[i - 1] + h[i]); A[i, i + 1] = h[i - 1]
        B[i] = 3 * (h[i] * dY[i - 1] + h[i - 1] * dY[i])
    A[0, 0] = h[1]; A[0, 1] = h[0] + h[1]
    B[0] = ((h[0] + 2 * (h[0] + h[1])) * h[1] * dY[0] + h[0] ** 2 * dY[1]) / (h[0] + h[1])
    A[-1, -1] = h[-2]; A[-1, -2] = h[-1] + h[-2]
    B[-1] = ((h[-1] ** 2) * dY[-2] + (2 * (h[-2] + h[-1]) + h[-1]) * h[-2] * dY[-1]) / (h[-2] + h[-1])
    return np.linalg.solve(A, B)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools/reference"))
import atlas, ocp
import gaits as gaitmod

path = sys.argv[1]
d = json.load(open(path))
con = d["constrained"]
c = float(d["time_penalty"])
claimed = float(con["value"])
L = max(abs(x) for lim in d["joint_limits"] for x in lim)
print("constrained keys:", list(con.keys()))
print("samples keys:", list(con["samples"].keys()))
for k, x in con.items():
    if k != "samples" and k != "starts": print("  ", k, "=", x)
print("   top-level keys:", list(d.keys()))
s = con["samples"]
t = np.asarray(s["t"], float)
R = np.asarray(s["r"], float)
V = np.asarray(s["rdot"], float)
tf, T = float(con["t_f"]), float(con["duration"])
print(f"t_f={tf!r} T={T!r} value={con.get('value')!r} n={len(t)} R{R.shape} V{V.shape} t[-1]-T={t[-1]-T:.3e}")
dt = np.diff(t); print("dt min/max", dt.min(), dt.max())

geom = atlas.geom("six_link_perfect")
gs = gaitmod.load_gaits(os.path.join(ROOT, "specs/gaits/six_link.toml"))
fw, tu = gs["forward"], gs["turning"]
t0 = fw.period / 6
e = lambda a, b: float(np.linalg.norm(np.asarray(a, float).ravel() - np.asarray(b, float).ravel()))
print("1. boundary errors (2-norm, max-abs):")
for name, a, b in [("r(0)-forward(t0)", R[0], fw.eval(t0)), ("rdot(0)-forward'(t0)", V[0], fw.eval(t0, 1)),
                   ("r(T)-turning(tf)", R[-1], tu.eval(tf * tu.period if False else tf)),
                   ("rdot(T)-turning'(tf)", V[-1], tu.eval(tf, 1))]:
    print(f"   {name:24s} {e(a,b):.3e}  {np.abs(np.asarray(a)-np.asarray(b)).max():.3e}")
print("   (t_f is taken as a time; turning period =", tu.period, ")")
print(f"2. max|alpha| = {np.abs(R).max():.10f} (joint {np.unravel_index(np.abs(R).argmax(), R.shape)}), limit {L}")

# Fornberg finite-difference weights (non-uniform-safe)
def fd_weights(z, x, m):
    n = len(x); cc = np.zeros((n, m + 1)); c1 = 1.0; c4 = x[0] - z; cc[0, 0] = 1.0
    for i in range(1, n):
        mn = min(i, m); c2 = 1.0; c5 = c4; c4 = x[i] - z
        for j in range(i):
            c3 = x[i] - x[j]; c2 *= c3
            if j == i - 1:
                for k in range(mn, 0, -1):
                    cc[i, k] = c1 * (k * cc[i - 1, k - 1] - c5 * cc[i - 1, k]) / c2
                cc[i, 0] = -c1 * c5 * cc[i - 1, 0] / c2
            for k in range(mn, 0, -1):
                cc[j, k] = (c4 * cc[j, k] - k * cc[j, k - 1]) / c3
            cc[j, 0] = c4 * cc[j, 0] / c3
        c1 = c2
    return cc[:, m]

def fd_deriv(t, Y, width):
    n = len(t); out = np.zeros_like(Y); h = width // 2
    for i in range(n):
        lo = min(max(i - h, 0), n - width); idx = np.arange(lo, lo + width)
        out[i] = fd_weights(t[i], t[idx], 1) @ Y[idx]
    return out

A = {}
A["spline(rdot)"] = spline_deriv(t, V)
A["FD7(rdot)"] = fd_deriv(t, V, 7)
A["FD9(rdot)"] = fd_deriv(t, V, 9)
# consistency: rdot vs d/dt r
print("   rdot vs FD9(r): max abs diff", np.abs(fd_deriv(t, R, 9) - V).max(), " max|rdot|", np.abs(V).max())

r = geom.r; n = geom.n
v = ca.SX.sym("v", n); w = ca.SX.sym("w", n); M = geom.M_expr
Cc = ca.jacobian(M @ v, r) @ v - 0.5 * ca.gradient(ca.bilin(M, v, v), r)
Ff = ca.Function("F", [r, v, w], [M @ w + Cc]).map(len(t))
Mf = ca.Function("M", [r], [M])
Lref = ocp.integrands(geom, "torque").map(len(t))
print("3. torque cost:")
jerk = np.diff(A["FD9(rdot)"], axis=0) / np.diff(t)[:, None]
print("   max|jerk| (diff of FD9 xddot)", np.abs(jerk).max(), " at sample", np.unravel_index(np.abs(jerk).argmax(), jerk.shape), "median", np.median(np.abs(jerk)))
res = {}
for k, W in A.items():
    F = np.array(Ff(R.T, V.T, W.T)).T
    rate = (F ** 2).sum(1)
    rate2 = np.array(Lref(R.T, V.T, W.T)).ravel()
    Jt, Js = np.trapezoid(rate, t), simpson(rate, x=t)
    res[k] = (F, rate, Jt, Js)
    print(f"   {k:13s} J_trap={Jt:.12e} J_simp={Js:.12e}  J+cT trap={Jt+c*T:.12e} simp={Js+c*T:.12e}"
          f"  rel vs claimed trap={(Jt+c*T)/claimed-1:+.3e} simp={(Js+c*T)/claimed-1:+.3e}  (ocp.integrands check {np.abs(rate2-rate).max():.1e})")
ks = list(A)
for k in ks[1:]:
    print(f"   max|xddot {ks[0]} - {k}| = {np.abs(A[ks[0]]-A[k]).max():.3e} (max|xddot| {np.abs(A[ks[0]]).max():.3e}); interior [5:-5] {np.abs(A[ks[0]]-A[k])[5:-5].max():.3e}")
print(f"   c*T = {c*T:.12e}; claimed value {claimed:.15e}; file value {con.get('value')}")
if "cost_rate" in s:
    cr = np.asarray(s["cost_rate"], float)
    F, rate, Jt, Js = res["FD9(rdot)"]
    print(f"   gaitspline cost_rate: trap {np.trapezoid(cr,t):.12e} simp {simpson(cr,x=t):.12e}; max|cr-rate|/max rate {np.abs(cr-rate).max()/rate.max():.3e}")
if "effort" in s:
    E = np.asarray(s["effort"], float)
    F = res["FD9(rdot)"][0]
    print("   effort shape", E.shape)
    def cmp(name, X):
        if X.shape != E.shape: print("   shape mismatch", name, X.shape); return
        print(f"   effort vs {name:10s}: max|diff|/max|X| = {np.abs(E-X).max()/np.abs(X).max():.3e}; interior[5:-5] {np.abs(E-X)[5:-5].max()/np.abs(X).max():.3e}")
    cmp("F", F); cmp("-F", -F)
    Ms = np.array([np.array(Mf(R[i])) for i in range(len(t))])
    cmp("M^-1 F", np.einsum("nij,nj->ni", np.linalg.inv(Ms), F))
    ratio = (E * F).sum() / (F * F).sum(); print("   best scalar fit effort ~ k F, k =", ratio)
    print(f"   int|effort|^2 dt: trap {np.trapezoid((E**2).sum(1),t):.12e} simp {simpson((E**2).sum(1),x=t):.12e}")
print("4. reference values: unconstrained best 6.129137722e-5 (max|a| 2.5968),  constrained best (touching) 6.150242821e-5")
for k in ks:
    val = res[k][3] + c * T
    print(f"   {k}: value {val:.10e}: {'ABOVE' if val > 6.129137722e-5 else 'BELOW'} ref unconstrained best ({val/6.129137722e-5-1:+.3e}); {'ABOVE' if val > 6.150242821e-5 else 'BELOW'} ref constrained best ({val/6.150242821e-5-1:+.3e})")
