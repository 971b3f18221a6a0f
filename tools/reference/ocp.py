"""Direct Gauss-Legendre collocation of the optimal gait-transition problems, solved by IPOPT.

Spline problems (perfect fluid): states (x, v), control w = xddot at the collocation points,
time scaled by the free duration T;  J = int_0^T L dt with
    acceleration:  L = g(a, a),       a = w + M^-1 C(x, v)   (covariant acceleration)
    torque:        L = F^T gt F,      F = M w + C(x, v)      (gt = actuator cometric)
where C_k = (d_i M_kj - 1/2 d_k M_ij) v^i v^j.  Objective J + c T; x(0), v(0) from the current
gait at t0; x(T), v(T) equal to the target gait at the free phase t_f.
Path problem (viscous): state x, control v, T = 1 fixed, minimise the energy int v^T D v dt
(its minimiser is the constant-speed shortest path, length = sqrt(energy)), x(1) on the target
gait at free t_f.
Optional joint limits |alpha_j| <= L_j (Transcription(joint_limit=...), or .limited(L)): simple
variable bounds on the position rows of X at every node (interval starts, collocation points, end);
exact at the nodes, between nodes the degree-d polynomial may exceed L by the interpolation error
(check with max_abs_angle).  Without a limit the NLP and its bounds are exactly the unconstrained ones.
expand=False keeps CasADi's MX graph instead of expanding the NLP to SX: the same NLP and derivatives (same
iterates up to round-off), much less memory (the expanded Hessian holds one copy of the per-point graph per
collocation point), about 2.5 times slower per iteration.
"""
import copy
import math

import casadi as ca
import numpy as np


def legendre_scheme(d):
    tau = [0.0] + list(ca.collocation_points(d, "legendre"))
    C = np.zeros((d + 1, d + 1))
    D = np.zeros(d + 1)
    B = np.zeros(d + 1)
    for j in range(d + 1):
        p = np.poly1d([1.0])
        for r in range(d + 1):
            if r != j:
                p *= np.poly1d([1.0, -tau[r]]) / (tau[j] - tau[r])
        D[j] = p(1.0)
        dp = np.polyder(p)
        for r in range(d + 1):
            C[j, r] = dp(tau[r])
        B[j] = np.polyint(p)(1.0)
    return np.array(tau), C, D, B


def lagrange_matrix(nodes, pts):
    """L[i, j] = l_j(pts[i]) for the Lagrange basis on nodes."""
    L = np.ones((len(pts), len(nodes)))
    for j, tj in enumerate(nodes):
        for r, tr in enumerate(nodes):
            if r != j:
                L[:, j] *= (np.asarray(pts) - tr) / (tj - tr)
    return L


def integrands(geom, cost):
    n = geom.n
    r = geom.r
    M = geom.M_expr
    v = ca.SX.sym("v", n)
    w = ca.SX.sym("w", n)
    if cost == "path":
        return ca.Function("L", [r, v, w], [ca.bilin(M, v, v)])
    Mv = M @ v
    Cc = ca.jacobian(Mv, r) @ v - 0.5 * ca.gradient(ca.bilin(M, v, v), r)
    if cost == "acceleration":
        a = w + ca.solve(M, Cc)
        L = ca.bilin(M, a, a)
    elif cost == "torque":
        F = M @ w + Cc
        L = ca.bilin(ca.DM(geom.cometric), F, F)
    else:
        raise ValueError(cost)
    return ca.Function("L", [r, v, w], [L])


def default_time_penalty(geom, cost, gait, samples=4096):
    """Period-average of the cost rate along the gait itself (trapezoid rule: spectral for periodic)."""
    f = integrands(geom, cost)
    t = np.arange(samples) * gait.period / samples
    X = np.array([gait.eval(ti) for ti in t]).T
    V = np.array([gait.eval(ti, 1) for ti in t]).T
    W = np.array([gait.eval(ti, 2) for ti in t]).T
    vals = np.array(f.map(samples)(X, V, W)).ravel()
    return float(vals.mean())


def lifted(geom, cost):
    """Geometry lifted into NLP variables: y = (upper triangle of M, its Jacobian) at each point.

    Returns G(x) -> y and L(y, v, w) -> cost rate; the NLP imposes y = G(x) per collocation point,
    which keeps the per-point Hessians small (same discretization, same optimum).
    """
    n = geom.n
    r = geom.r
    pairs = [(i, j) for i in range(n) for j in range(i, n)]
    idx = {}
    for q, (i, j) in enumerate(pairs):
        idx[(i, j)] = idx[(j, i)] = q
    nm = len(pairs)
    mv = ca.vertcat(*[geom.M_expr[i, j] for (i, j) in pairs])
    y_sym_m = ca.SX.sym("m", nm)
    Msym = ca.vertcat(*[ca.horzcat(*[y_sym_m[idx[(i, j)]] for j in range(n)]) for i in range(n)])
    v = ca.SX.sym("v", n)
    w = ca.SX.sym("w", n)
    if cost == "path":
        G = ca.Function("G", [r], [mv])
        return G, ca.Function("L", [y_sym_m, v, w], [ca.bilin(Msym, v, v)]), nm
    dm = ca.jacobian(mv, r)  # nm x n
    G = ca.Function("G", [r], [ca.vertcat(mv, ca.vec(dm))])
    y_dm = ca.SX.sym("dm", nm, n)
    dM = [ca.vertcat(*[ca.horzcat(*[y_dm[idx[(i, j)], k] for j in range(n)]) for i in range(n)]) for k in range(n)]
    Dv = sum(v[k] * dM[k] for k in range(n))
    Cc = Dv @ v - 0.5 * ca.vertcat(*[ca.bilin(dM[k], v, v) for k in range(n)])
    if cost == "acceleration":
        a = w + ca.solve(Msym, Cc)
        L = ca.bilin(Msym, a, a)
    else:
        F = Msym @ w + Cc
        L = ca.bilin(ca.DM(geom.cometric), F, F)
    y = ca.vertcat(y_sym_m, ca.vec(y_dm))
    return G, ca.Function("L", [y, v, w], [L]), nm * (n + 1)


class Transcription:
    """One IPOPT solver per (geometry, cost, target gait, mesh); t0 data and c are parameters."""

    def __init__(self, geom, cost, target, K=20, d=5, tol=1e-11, max_iter=300, Tmax=20.0, jit=False, lift=False,
                 joint_limit=None, expand=True):
        self.geom, self.cost, self.target, self.K, self.d = geom, cost, target, K, d
        self.joint_limit = None
        n = geom.n
        self.n = n
        tau, C, D, B = legendre_scheme(d)
        self.tau, self.B = tau, B
        f = integrands(geom, cost)
        self.f = f
        spline = cost != "path"
        ns = 2 * n if spline else n
        self.ns = ns
        if lift:
            Gf, Lf, ny = lifted(geom, cost)
        else:
            Gf, ny = ca.Function("G", [geom.r], [ca.SX(0, 1)]), 0
            Lf = f
        self.ny = ny
        h = 1.0 / K
        npts = K * d
        tf = ca.MX.sym("tf")
        T = ca.MX.sym("T") if spline else ca.MX(1.0)
        Xs = ca.MX.sym("X", ns, K * (d + 1) + 1)
        Us = ca.MX.sym("U", n, K * d)
        Ys = ca.MX.sym("Y", ny, npts)
        p = ca.MX.sym("p", 2 * n + 2)  # x0, v0, c, scale
        x0, v0, c, scale = p[:n], p[n:2 * n], p[2 * n], p[2 * n + 1]
        # collocation residuals as sparse linear maps of X (per interval: Xk (ns x d+1) @ C[:, 1:])
        Cm = ca.DM(C[:, 1:])
        Dm = ca.DM(D)
        g = []
        Xp, Xe_int = [], []
        for k in range(K):
            Xk = Xs[:, k * (d + 1):(k + 1) * (d + 1)]
            Xp.append(ca.mtimes(Xk, Cm))
            Xe_int.append(ca.mtimes(Xk, Dm))
        Xp = ca.horzcat(*Xp)                      # ns x K d, derivative at collocation points
        Xe_int = ca.horzcat(*Xe_int)              # ns x K
        colcols = [k * (d + 1) + j for k in range(K) for j in range(1, d + 1)]
        Xc = Xs[:, colcols]                       # ns x K d
        if spline:
            g.append(ca.vec(Xp - h * T * ca.vertcat(Xc[n:, :], Us)))
        else:
            g.append(ca.vec(Xp - h * Us))
        starts_next = Xs[:, [(k + 1) * (d + 1) for k in range(K - 1)] + [K * (d + 1)]]
        g.append(ca.vec(starts_next - Xe_int))
        if lift:
            g.append(ca.vec(Ys - Gf.map(npts)(Xc[:n, :])))
        wq = ca.DM(np.tile(B[1:], K) * h).T       # 1 x K d
        if spline:
            Lv = Lf.map(npts)(Ys if lift else Xc[:n, :], Xc[n:, :], Us)
            J = T * ca.mtimes(Lv, wq.T)
        else:
            Lv = Lf.map(npts)(Ys if lift else Xc[:n, :], Us, Us)
            J = ca.mtimes(Lv, wq.T)
        X0 = Xs[:, 0]
        Xe = Xs[:, -1]
        if spline:
            g.append(X0 - ca.vertcat(x0, v0))
            g.append(Xe - ca.vertcat(target.eval(tf), target.eval(tf, 1)))
            obj = (J + c * T) / scale
            z = ca.vertcat(tf, T, ca.vec(Xs), ca.vec(Us), ca.vec(Ys))
        else:
            g.append(X0 - x0)
            g.append(Xe - target.eval(tf))
            obj = J / scale
            z = ca.vertcat(tf, ca.vec(Xs), ca.vec(Us), ca.vec(Ys))
        self.Gmap = Gf.map(npts)
        self.colcols = colcols
        g = ca.vertcat(*g)
        self.nz = z.shape[0]
        self.ng = g.shape[0]
        self.J_fun = ca.Function("J", [z, p], [J])
        opts = {"ipopt.tol": tol, "ipopt.acceptable_tol": 1e-8, "ipopt.max_iter": max_iter,
                "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.mu_strategy": "adaptive", "expand": bool(expand)}
        if jit:
            opts.update({"jit": True, "compiler": "shell",
                         "jit_options": {"flags": ["-O1"], "verbose": False}})
        self._nlp, self._opts = {"x": z, "p": p, "f": obj, "g": g}, opts
        self.solver = ca.nlpsol("S", "ipopt", self._nlp, opts)
        self.spline = spline
        self.Tmax = Tmax
        self.joint_limit = self._limits(joint_limit)

    # ---- joint limits -----------------------------------------------------------------
    def _limits(self, L):
        if L is None:
            return None
        L = np.broadcast_to(np.asarray(L, dtype=float), (self.n,)).copy()
        if np.any(L <= 0):
            raise ValueError("joint limits must be positive")
        return L

    def limited(self, L, ipopt_options=None):
        """The same transcription with joint limits |alpha_j| <= L_j; it shares the IPOPT solver unless
        ipopt_options (e.g. a small mu_init and bound_push for warm starts) are given."""
        t = copy.copy(self)
        t.joint_limit = self._limits(L)
        if ipopt_options:
            opts = dict(self._opts)
            opts.update(ipopt_options)
            t.solver = ca.nlpsol("S", "ipopt", self._nlp, opts)
        return t

    def x_offset(self):
        """index of vec(X) in z."""
        return 2 if self.spline else 1

    def position_bound_indices(self):
        """idx[j, m]: index in z of joint j's position at X column m."""
        ncols = self.K * (self.d + 1) + 1
        m = np.arange(ncols)
        return np.array([self.x_offset() + m * self.ns + j for j in range(self.n)])

    # ---- packing --------------------------------------------------------------------
    def pack(self, tf, T, X, U):
        parts = [np.atleast_1d(tf)]
        if self.spline:
            parts.append(np.atleast_1d(T))
        parts += [X.T.ravel(), U.T.ravel()]  # column-major vec of (ns x N) == row-major of X.T
        if self.ny:
            Y = np.array(self.Gmap(X[:self.n, self.colcols]))
            parts.append(Y.T.ravel())
        return np.concatenate(parts)

    def unpack(self, z):
        z = np.asarray(z).ravel()
        i = 0
        tf = z[0]; i = 1
        T = 1.0
        if self.spline:
            T = z[1]; i = 2
        nX = self.ns * (self.K * (self.d + 1) + 1)
        X = z[i:i + nX].reshape(-1, self.ns).T
        nU = self.n * self.K * self.d
        U = z[i + nX:i + nX + nU].reshape(-1, self.n).T
        return tf, T, X, U

    def times(self):
        """normalised times of all X columns and of the U columns."""
        K, d, tau = self.K, self.d, self.tau
        tx = [(k + tau[j]) / K for k in range(K) for j in range(d + 1)] + [1.0]
        tu = [(k + tau[j]) / K for k in range(K) for j in range(1, d + 1)]
        return np.array(tx), np.array(tu)

    # ---- initial guesses --------------------------------------------------------------
    def guess_from_curve(self, tf, T, pos, vel, acc):
        """pos/vel/acc: functions of normalised time s in [0,1] (physical derivatives)."""
        tx, tu = self.times()
        if self.spline:
            X = np.vstack([np.column_stack([pos(s) for s in tx]), np.column_stack([vel(s) for s in tx])])
            U = np.column_stack([acc(s) for s in tu])
        else:
            X = np.column_stack([pos(s) for s in tx])
            U = np.column_stack([vel(s) for s in tu])
        return self.pack(tf, T, X, U)

    def hermite_guess(self, x0, v0, tf, T):
        x1 = np.asarray(self.target.eval(tf)).ravel()
        v1 = np.asarray(self.target.eval(tf, 1)).ravel()
        if not self.spline:
            return self.guess_from_curve(tf, 1.0, lambda s: x0 + s * (x1 - x0), lambda s: x1 - x0, None)

        def pos(s):
            return ((2 * s**3 - 3 * s**2 + 1) * x0 + (s**3 - 2 * s**2 + s) * T * v0
                    + (-2 * s**3 + 3 * s**2) * x1 + (s**3 - s**2) * T * v1)

        def vel(s):
            return ((6 * s**2 - 6 * s) * x0 + (3 * s**2 - 4 * s + 1) * T * v0
                    + (-6 * s**2 + 6 * s) * x1 + (3 * s**2 - 2 * s) * T * v1) / T

        def acc(s):
            return ((12 * s - 6) * x0 + (6 * s - 4) * T * v0 + (-12 * s + 6) * x1
                    + (6 * s - 2) * T * v1) / T**2
        return self.guess_from_curve(tf, T, pos, vel, acc)

    def interpolate_from(self, other, zo):
        """Warm start on this mesh from another transcription's solution zo."""
        tf, T, X, U = other.unpack(zo)
        Ko, do, tau = other.K, other.d, other.tau

        def evalX(s):
            k = min(int(s * Ko), Ko - 1)
            loc = s * Ko - k
            Lm = lagrange_matrix(tau, [loc])[0]
            return X[:, k * (do + 1):(k + 1) * (do + 1)] @ Lm

        def evalU(s):
            k = min(int(s * Ko), Ko - 1)
            loc = s * Ko - k
            Lm = lagrange_matrix(tau[1:], [loc])[0]
            return U[:, k * do:(k + 1) * do] @ Lm
        tx, tu = self.times()
        Xn = np.column_stack([evalX(s) for s in tx])
        Un = np.column_stack([evalU(s) for s in tu])
        return self.pack(tf, T, Xn, Un)

    # ---- solve ----------------------------------------------------------------------
    def solve(self, z0, x0, v0, c, scale, fix=False):
        p = np.concatenate([x0, v0 if self.spline else np.zeros(self.n), [c if c else 0.0, scale]])
        tf0 = z0[0]
        P = self.target.period
        lbx = -np.inf * np.ones(self.nz)
        ubx = np.inf * np.ones(self.nz)
        lbx[0], ubx[0] = tf0 - 1.5 * P, tf0 + 1.5 * P
        if self.spline:
            lbx[1], ubx[1] = 3e-3 * P, self.Tmax * P
        if fix:
            lbx[0] = ubx[0] = tf0
            if self.spline:
                lbx[1] = ubx[1] = z0[1]
        if self.joint_limit is not None:
            idx = self.position_bound_indices()
            for j in range(self.n):
                lbx[idx[j]] = -self.joint_limit[j]
                ubx[idx[j]] = self.joint_limit[j]
        sol = self.solver(x0=z0, p=p, lbx=lbx, ubx=ubx, lbg=0, ubg=0)
        st = self.solver.stats()
        z = np.array(sol["x"]).ravel()
        tf, T, X, U = self.unpack(z)
        J = float(self.J_fun(z, p))
        gmax = float(np.abs(np.array(sol["g"])).max())
        res = {"status": st["return_status"], "success": bool(st["success"]),
               "iters": st["iter_count"], "gmax": gmax, "z": z,
               "t_f": float(tf % P), "t_f_raw": float(tf)}
        if self.spline:
            res.update(T=float(T), J=J, value=J + c * float(T))
        else:
            res.update(T=None, J=None, value=math.sqrt(max(J, 0.0)), energy=J)
        res["max_abs_joint_angle"] = self.max_abs_angle(z)
        if self.joint_limit is not None:
            # multipliers of J + cT (the NLP objective is divided by scale)
            res["lam_x"] = np.array(sol["lam_x"]).ravel() * scale
            res["max_abs_joint_angle_nodes"] = float(np.abs(X[:self.n, :]).max())
        return res

    def active_arcs(self, z, lam_x=None, tol=1e-6, per=40):
        """Where |alpha_j| >= L_j - tol, per joint and bound, on a dense sampling of the solution
        (per + 1 equispaced samples per interval, plus all nodes).  Each arc: normalised entry/exit times s0, s1,
        physical times T s0, T s1, the nodes inside it and their bound multipliers (lam_x of that
        bound, in units of J + cT; > 0 means the bound pushes, by IPOPT's sign convention upper
        bounds have lam >= 0 and lower bounds lam <= 0)."""
        if self.joint_limit is None:
            return []
        tf, T, X, U = self.unpack(z)
        K, d, tau = self.K, self.d, self.tau
        loc = np.linspace(0, 1, per + 1)
        Lm = lagrange_matrix(tau, loc)
        s_list, a_list = [], []
        for k in range(K):
            Xk = X[:self.n, k * (d + 1):(k + 1) * (d + 1)]
            s_list.append((k + loc) / K)
            a_list.append(Xk @ Lm.T)
        tx, _ = self.times()
        s_list.append(tx)
        a_list.append(X[:self.n, :])              # the nodes themselves, where the bound is imposed
        s = np.concatenate(s_list)
        A = np.hstack(a_list)
        order = np.argsort(s, kind="stable")
        s, A = s[order], A[:, order]
        idx = self.position_bound_indices()
        arcs = []
        for j in range(self.n):
            L = self.joint_limit[j]
            for side, sign in (("upper", 1.0), ("lower", -1.0)):
                act = sign * A[j] >= L - tol
                i = 0
                while i < len(s):
                    if not act[i]:
                        i += 1
                        continue
                    i1 = i
                    while i1 + 1 < len(s) and act[i1 + 1]:
                        i1 += 1
                    s0, s1 = float(s[i]), float(s[i1])
                    nodes = [m for m in range(len(tx)) if s0 - 1e-12 <= tx[m] <= s1 + 1e-12
                             and sign * X[j, m] >= L - tol]
                    arc = {"joint": j, "bound": side, "limit": float(sign * L),
                           "s_entry": s0, "s_exit": s1, "t_entry": float(T * s0), "t_exit": float(T * s1),
                           "max_abs_angle": float(np.abs(A[j, i:i1 + 1]).max()),
                           "node_s": [float(tx[m]) for m in nodes]}
                    if lam_x is not None:
                        lam = [float(lam_x[idx[j, m]]) for m in nodes]
                        arc["node_multipliers"] = lam
                        arc["multiplier_sum"] = float(sum(lam))
                    arcs.append(arc)
                    i = i1 + 1
        return arcs

    def max_abs_angle(self, z, per=40):
        tf, T, X, U = self.unpack(z)
        d, tau = self.d, self.tau
        loc = np.linspace(0, 1, per + 1)
        Lm = lagrange_matrix(tau, loc)
        m = 0.0
        for k in range(self.K):
            Xk = X[:self.n, k * (d + 1):(k + 1) * (d + 1)]
            m = max(m, float(np.abs(Xk @ Lm.T).max()))
        return m
