"""Planar N-link swimmer geometry in CasADi (SX), written from the physics description.

Each link i has a pose G_i = (x_i, y_i, theta_i) in the frame of link 1 (the tail).  Body-frame
shape Jacobians are obtained by symbolic differentiation of those poses (body velocity
R(theta)^T d(x, y), d theta), the base frame B(r) likewise.  Every link gets a 3x3 body-frame
matrix K_i (viscous drag or rigid-body-plus-added inertia); pulling back to (xi, rdot) and
eliminating xi by the zero-net-wrench / zero-momentum row gives the connection A and the reduced
metric (Schur complement).
"""
import math
import tomllib

import casadi as ca


def _rot(th):
    c, s = ca.cos(th), ca.sin(th)
    return c, s


def se2_mul(g, h):
    x, y, t = g
    c, s = _rot(t)
    return (x + c * h[0] - s * h[1], y + s * h[0] + c * h[1], t + h[2])


def se2_inv(g):
    x, y, t = g
    c, s = _rot(t)
    return (-(c * x + s * y), -(-s * x + c * y), -t)


def ad(g):
    """Adjoint of g = (x, y, th) acting on body twists (vx, vy, w)."""
    x, y, t = g
    c, s = _rot(t)
    return ca.vertcat(ca.horzcat(c, -s, y), ca.horzcat(s, c, -x), ca.horzcat(0, 0, 1))


def body_jacobian(g, r):
    """3 x m map from rdot to the body twist of frame g(r) (relative to a fixed frame)."""
    x, y, t = g
    c, s = _rot(t)
    dx = ca.jacobian(x, r)
    dy = ca.jacobian(y, r)
    dt = ca.jacobian(t, r)
    return ca.vertcat(c * dx + s * dy, -s * dx + c * dy, dt)


def load_spec(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


class Swimmer:
    """Symbolic metric (and connection) of a swimmer spec (dict as in specs/*.toml)."""

    def __init__(self, spec):
        self.spec = spec
        body = spec["body"]
        N = int(body["links"])
        w = body.get("link_lengths", [1.0] * N)
        L = float(body["total_length"])
        self.N, self.n = N, N - 1
        self.ell = [L * wi / sum(w) for wi in w]
        self.eps = float(body["aspect_ratio"])
        self.base = body.get("base_frame", "center")
        fl = spec["fluid"]
        self.model = fl["model"]
        act = spec.get("actuation", {})
        com = act.get("cometric", "identity")
        import numpy as np
        self.cometric = np.eye(self.n) if com == "identity" else np.array(com, dtype=float)
        jl = act.get("joint_limits", None)
        self.joint_limits = jl
        r = ca.SX.sym("r", self.n)
        self.r = r
        ell = self.ell
        # link poses in the tail frame, and joint frames
        G = [(ca.SX(0), ca.SX(0), ca.SX(0))]
        H = []
        for j in range(N - 1):
            Hj = se2_mul(G[j], (ell[j] / 2, 0, 0))
            H.append(Hj)
            G.append(se2_mul(se2_mul(Hj, (0, 0, r[j])), (ell[j + 1] / 2, 0, 0)))
        B = self._base(G, H, r)
        JB = body_jacobian(B, r)
        Binv = se2_inv(B)
        Mfull = ca.SX.zeros(3 + self.n, 3 + self.n)
        for i in range(N):
            gi = se2_mul(Binv, G[i])
            Ji = body_jacobian(G[i], r) - ad(se2_inv(gi)) @ JB
            Jfull = ca.horzcat(ad(se2_inv(gi)), Ji)
            Mfull += Jfull.T @ self._link_matrix(i) @ Jfull
        Mgg = Mfull[:3, :3]
        Mgr = Mfull[:3, 3:]
        Mrr = Mfull[3:, 3:]
        A = ca.solve(Mgg, Mgr)
        Mred = Mrr - Mgr.T @ A
        Mred = 0.5 * (Mred + Mred.T)
        self.A_fun = ca.Function("A", [r], [A])
        self.M_expr = Mred
        self.M_fun = ca.Function("M", [r], [Mred])

    def _base(self, G, H, r):
        N, b = self.N, self.base
        if isinstance(b, int) or (isinstance(b, str) and b.isdigit()):
            return G[int(b) - 1]
        if b == "tail":
            return G[0]
        if b == "head":
            return G[N - 1]
        if b in ("center", "centered", "midpoint-tangent"):
            if N % 2 == 1:
                return G[(N + 1) // 2 - 1]
            j = N // 2  # joint j (1-based) between links j and j+1
            return se2_mul(H[j - 1], (0, 0, r[j - 1] / 2))
        if b == "com-mean":
            L = sum(self.ell)
            x = sum(self.ell[i] * G[i][0] for i in range(N)) / L
            y = sum(self.ell[i] * G[i][1] for i in range(N)) / L
            t = sum(self.ell[i] * G[i][2] for i in range(N)) / L
            return (x, y, t)
        raise ValueError(f"unknown base frame {b!r}")

    def _link_matrix(self, i):
        l = self.ell[i]
        fl = self.spec["fluid"]
        if self.model == "viscous":
            c = float(fl["drag_coefficient"])
            k = float(fl["drag_ratio"])
            return ca.diag(ca.DM([c * l, c * k * l, c * k * l ** 3 / 12]))
        if self.model == "perfect":
            rf = float(fl["fluid_density"])
            rb = float(fl["body_density"])
            a = l / 2
            bb = self.eps * a
            m = rb * math.pi * a * bb
            I = m * (a * a + bb * bb) / 4
            return ca.diag(ca.DM([m + rf * math.pi * bb * bb, m + rf * math.pi * a * a,
                                  I + rf * math.pi / 8 * (a * a - bb * bb) ** 2]))
        raise ValueError(self.model)


class ClosedFormMetric:
    """The closed-form two-joint test metric of tests/data/reference/test_metric_transitions.json."""

    def __init__(self):
        import numpy as np
        r = ca.SX.sym("r", 2)
        self.r = r
        self.n = 2
        g12 = 0.5 + ca.cos(r[0] + r[1]) / 4
        self.M_expr = ca.vertcat(ca.horzcat(2 + ca.cos(r[1]), g12), ca.horzcat(g12, 2 + ca.cos(r[0])))
        self.M_fun = ca.Function("M", [r], [self.M_expr])
        self.cometric = np.eye(2)
        self.joint_limits = None
