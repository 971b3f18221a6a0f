"""Fourier-series gaits: alpha_j(t) = offset[j] + sum_k cos[k-1][j] cos(k w t) + sin[k-1][j] sin(k w t)."""
import math
import tomllib

import numpy as np


class Gait:
    def __init__(self, name, period, offset, cos, sin):
        self.name = name
        self.period = float(period)
        self.omega = 2 * math.pi / self.period
        self.offset = np.array(offset, dtype=float)
        self.cos = np.array(cos, dtype=float).reshape(-1, len(offset))
        self.sin = np.array(sin, dtype=float).reshape(-1, len(offset))

    def eval(self, t, deriv=0):
        """deriv-th time derivative of the shape at time t (numpy or casadi scalar t)."""
        import casadi as ca
        sym = isinstance(t, (ca.SX, ca.MX))
        cosf = ca.cos if sym else np.cos
        sinf = ca.sin if sym else np.sin
        out = 0 if deriv else (ca.DM(self.offset) if sym else self.offset.copy())
        for k in range(self.cos.shape[0]):
            kw = (k + 1) * self.omega
            c, s = cosf(kw * t), sinf(kw * t)
            # d^p/dt^p of (C cos + S sin)
            p = deriv % 4
            if p == 0:
                ck, sk = c, s
            elif p == 1:
                ck, sk = -s, c
            elif p == 2:
                ck, sk = -c, -s
            else:
                ck, sk = s, -c
            f = kw ** deriv
            C = ca.DM(self.cos[k]) if sym else self.cos[k]
            S = ca.DM(self.sin[k]) if sym else self.sin[k]
            out = out + f * (C * ck + S * sk)
        return out


def load_gaits(path):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    return {g["name"]: Gait(g["name"], g["period"], g["offset"], g["cos"], g["sin"]) for g in d["gait"]}


def gait_from_json(d):
    om = float(d["omega"])
    return Gait("", 2 * math.pi / om, d["offset"], d["cos"], d["sin"])
