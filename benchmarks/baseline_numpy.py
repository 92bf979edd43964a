"""The baseline of the flow benchmark: SPEC 3 written the obvious way, one numpy step per
obstacle (what a port of the MATLAB thesis code looks like). Not used by the package."""

from __future__ import annotations

import numpy as np


def ubar_baseline(p, goal, centers, axes, exps, rotations, velocities, speed=1.0, rho0=1.0,
                  sigma0=1.0, theta=0.0, lam=8.0):
    d_goal = np.linalg.norm(p - goal)
    u = -speed * (p - goal) / d_goal
    mats, gams, vts = [], [], []
    for c, s, e, rot, vel in zip(centers, axes, exps, rotations, velocities, strict=True):
        x = rot.T @ (p - c)
        gam = np.sum(np.abs(x / s) ** (2 * e))
        n = rot @ (2 * e * np.sign(x) * np.abs(x / s) ** (2 * e - 1) / s)
        f = np.exp(1 - 1 / (np.linalg.norm(p - c) * d_goal))
        rho, sigma = rho0 * f, sigma0 * f
        t1 = np.array([n[1], -n[0], 0.0])
        t2 = np.cross(n, t1)
        t = np.cos(theta) * t1 / np.linalg.norm(t1) + np.sin(theta) * t2 / np.linalg.norm(t2)
        m = (np.eye(3) - np.outer(n, n) / (abs(gam) ** (1 / rho) * (n @ n))
             + np.outer(t, n) / (abs(gam) ** (1 / sigma) * np.linalg.norm(t) * np.linalg.norm(n)))
        if n @ (u - vel) >= 0:
            m = np.eye(3)
        mats.append(m)
        gams.append(gam)
        vts.append(np.exp(-(gam - 1) / lam) * vel)
    g = np.maximum(np.array(gams) - 1, 1e-12)
    w = np.array([np.prod([g[i] / (g[i] + g[k]) for i in range(len(g)) if i != k])
                  for k in range(len(g))])
    w = w / np.sum(w)
    m = sum(wk * mk for wk, mk in zip(w, mats, strict=True))
    vts = np.array(vts)
    v = vts[np.argmax(np.linalg.norm(vts, axis=1))]
    return m @ (u - v) + v
