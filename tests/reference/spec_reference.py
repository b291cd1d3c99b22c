#!/usr/bin/env python3
"""Independent reference implementation of the paper scenario, for cross-checking.

This file was written from ``/work/shared/reference/SPEC.md`` (sections 1-5)
only, without reading the project's Rust code, so that the Rust simulation
can be checked against a second, independent implementation. It uses the
Python 3 standard library only (no numpy).

What it implements (SPEC section numbers):

1. Plant: 2-DOF planar arm, H(q) of (35), the corrected Coriolis matrix
   ``C = [[-h q2', -h (q1' + q2')], [h q1', 0]]`` with ``h = m2 l1 l2 sin q2``,
   G(q) of (37), Fv = diag(0.5, 0.5), disturbance (38) evaluated at every
   RK4 stage time, loss-of-effectiveness fault (39) ``tau_f = [-0.4 u1, -0.3 u2]``
   acting on [t_k, t_k+1) iff ``k Ts > 3`` with the command held over the sample.
   Zero initial state.
2. Reference trajectory (40).
3. Sampled loop: Ts = 1 ms, ``t_k = k * Ts`` (a product, never accumulated),
   zero-order hold, classic RK4 with 10 sub-steps per sample, T = 10 s
   (10 000 samples, 10 001 logged rows; the controller also runs at t = T and
   that command is logged but not applied).
4. OFASTSMC with the paper observer (7), in two variants:
   ``ofastsmc-paper`` (law (9) as printed, ``- H qd''``) and
   ``ofastsmc-corrected`` (``+ H (qd'' - Psi)``, eps = 1e-3, Psi_max = 50).
5. ``agitsmc``: the AGITSMC reconstruction of SPEC section 5.

Output: a CSV with header ``t,q_1,q_2,dq_1,dq_2,u_1,u_2``, one row per sample,
numbers printed with ``repr()`` (shortest round-trip).

Regenerating the fixtures (from the repository root ``/work/main``)::

    python3 tests/reference/spec_reference.py --all tests/reference

or one controller at a time::

    python3 tests/reference/spec_reference.py --controller ofastsmc-corrected \\
        --out tests/reference/ofastsmc-corrected.csv
    python3 tests/reference/spec_reference.py --controller agitsmc \\
        --out tests/reference/agitsmc.csv
    python3 tests/reference/spec_reference.py --controller ofastsmc-paper \\
        --out tests/reference/ofastsmc-paper.csv

``--every K`` writes only every K-th row (row 0 is always written).

Note (SPEC section 4): the paper law's runs are chaotic after about 1.4 s, so
implementations agree on ``ofastsmc-paper`` only over about the first second.
"""

import argparse
import math
import os
import sys

# ---------------------------------------------------------------------------
# Scenario constants (SPEC sections 1-5)
# ---------------------------------------------------------------------------

M1 = 0.5
M2 = 1.5
L1 = 1.0
L2 = 0.85
GRAV = 9.81
FV = (0.5, 0.5)  # Fv = diag(0.5, 0.5)

TS = 1e-3          # controller sample time
SUBSTEPS = 10      # RK4 sub-steps per sample
N_SAMPLES = 10000  # T = 10 s
FAULT_T = 3.0      # fault acts on [t_k, t_k+1) iff k*Ts > 3
FAULT_GAIN = (-0.4, -0.3)

# OFASTSMC (section 4)
LAMBDA = 10.0
ALPHA1 = 5.0
ALPHA2 = 3.0
RHO = 0.5
GAMMA1 = 10.0
GAMMA2 = 3.0
KAPPA1 = 2.0
KAPPA2 = 2.0
PHI = 0.05
K1_0 = 5.0
K2_0 = 5.0
LAMBDA0 = 0.05
K_MAX = 100.0
EPS = 1e-3
PSI_MAX = 50.0

# AGITSMC reconstruction (section 5)
BETA = 3.0
AK1 = 10.0
AK2 = 4.0
AK3 = 2.0
GAMMA3 = 5.0 / 3.0
GAMMA4 = 3.0 / 5.0
GV = 2.0 * GAMMA4 / (1.0 + GAMMA4)
A_PHI = 0.05
A_GAMMA_K = 5.0
A_K_MAX = 100.0

CONTROLLERS = ("ofastsmc-paper", "ofastsmc-corrected", "agitsmc")


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------

def sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


def sig(x, p):
    """sig^p(x) = |x|^p sign(x)."""
    return abs(x) ** p * sign(x)


def sat(x):
    """sat(x) = clamp(x, -1, 1)."""
    if x > 1.0:
        return 1.0
    if x < -1.0:
        return -1.0
    return x


def clamp(x, lo, hi):
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


# ---------------------------------------------------------------------------
# Model (section 1). The controllers use the same model as the plant.
# ---------------------------------------------------------------------------

def inertia(q):
    """H(q) of (35), returned as (H11, H12, H22)."""
    c2 = math.cos(q[1])
    h11 = M1 * L1 * L1 + M2 * (L1 * L1 + L2 * L2 + 2.0 * L1 * L2 * c2)
    h12 = M2 * (L2 * L2 + L1 * L2 * c2)
    h22 = M2 * L2 * L2
    return h11, h12, h22


def coriolis_times_dq(q, dq):
    """C(q, q') q' with the corrected C of SPEC section 1."""
    h = M2 * L1 * L2 * math.sin(q[1])
    # C = [[-h dq2, -h (dq1 + dq2)], [h dq1, 0]]
    c1 = -h * dq[1] * dq[0] + (-h * (dq[0] + dq[1])) * dq[1]
    c2 = h * dq[0] * dq[0]
    return c1, c2


def gravity(q):
    """G(q) of (37)."""
    s1 = math.sin(q[0])
    s12 = math.sin(q[0] + q[1])
    g1 = (M1 + M2) * GRAV * L1 * s1 + M2 * GRAV * L2 * s12
    g2 = M2 * GRAV * L2 * s12
    return g1, g2


def friction(dq):
    """Fv q'."""
    return FV[0] * dq[0], FV[1] * dq[1]


def h_times(hm, v):
    h11, h12, h22 = hm
    return h11 * v[0] + h12 * v[1], h12 * v[0] + h22 * v[1]


def h_solve(hm, r):
    """Solve H x = r with the closed-form 2x2 inverse."""
    h11, h12, h22 = hm
    det = h11 * h22 - h12 * h12
    x1 = (h22 * r[0] - h12 * r[1]) / det
    x2 = (h11 * r[1] - h12 * r[0]) / det
    return x1, x2


def disturbance(t):
    """tau_d(t) of (38)."""
    return math.sin(t), 0.5 * math.cos(2.0 * t)


def reference(t):
    """(qd, qd', qd'') of (40)."""
    et = math.exp(-t)
    qd = (1.5 - et, 1.0 + 0.5 * math.sin(0.5 * t))
    dqd = (et, 0.25 * math.cos(0.5 * t))
    ddqd = (-et, -0.125 * math.sin(0.5 * t))
    return qd, dqd, ddqd


# ---------------------------------------------------------------------------
# Plant integration (sections 1, 3)
# ---------------------------------------------------------------------------

def plant_deriv(t, x, tau):
    """x = (q1, q2, dq1, dq2); tau = applied torque (command + fault), held."""
    q = (x[0], x[1])
    dq = (x[2], x[3])
    hm = inertia(q)
    cq = coriolis_times_dq(q, dq)
    g = gravity(q)
    f = friction(dq)
    d = disturbance(t)
    rhs = (
        tau[0] + d[0] - cq[0] - g[0] - f[0],
        tau[1] + d[1] - cq[1] - g[1] - f[1],
    )
    ddq = h_solve(hm, rhs)
    return (dq[0], dq[1], ddq[0], ddq[1])


def rk4_step(t, x, tau, h):
    k1 = plant_deriv(t, x, tau)
    x2 = tuple(x[i] + 0.5 * h * k1[i] for i in range(4))
    k2 = plant_deriv(t + 0.5 * h, x2, tau)
    x3 = tuple(x[i] + 0.5 * h * k2[i] for i in range(4))
    k3 = plant_deriv(t + 0.5 * h, x3, tau)
    x4 = tuple(x[i] + h * k3[i] for i in range(4))
    k4 = plant_deriv(t + h, x4, tau)
    return tuple(
        x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        for i in range(4)
    )


def integrate_sample(t_k, x, tau):
    """Integrate from t_k over one sample with SUBSTEPS RK4 steps."""
    h = TS / SUBSTEPS
    for j in range(SUBSTEPS):
        x = rk4_step(t_k + j * h, x, tau, h)
    return x


# ---------------------------------------------------------------------------
# Controllers (sections 4, 5)
# ---------------------------------------------------------------------------

class Ofastsmc:
    """OFASTSMC with the paper observer (7); law 'paper' or 'corrected'."""

    def __init__(self, corrected):
        self.corrected = corrected
        self.k1 = [K1_0, K1_0]
        self.k2 = [K2_0, K2_0]
        self.s_prev = None

    def step(self, t, q, dq):
        qd, dqd, ddqd = reference(t)
        e1 = (q[0] - qd[0], q[1] - qd[1])
        e2 = (dq[0] - dqd[0], dq[1] - dqd[1])
        p1 = tuple(1.0 / (1.0 + KAPPA1 * math.exp(-abs(dq[i]))) for i in range(2))
        p2 = tuple(1.0 / (1.0 + KAPPA2 * math.exp(-abs(ddqd[i]))) for i in range(2))
        s = tuple(
            e2[i] + ALPHA1 * sig(e1[i], p1[i]) + ALPHA2 * sig(e1[i], p2[i])
            for i in range(2)
        )
        # Observer (7): first estimate is 0 (s_prev = s at the first step).
        if self.s_prev is None:
            self.s_prev = s
        tau_hat = tuple(LAMBDA0 * (s[i] - self.s_prev[i]) / TS for i in range(2))
        self.s_prev = s

        hm = inertia(q)
        cq = coriolis_times_dq(q, dq)
        g = gravity(q)
        f = friction(dq)
        if self.corrected:
            psi = []
            for i in range(2):
                a = max(abs(e1[i]), EPS)
                v = (ALPHA1 * p1[i] * a ** (p1[i] - 1.0)
                     + ALPHA2 * p2[i] * a ** (p2[i] - 1.0)) * e2[i]
                psi.append(clamp(v, -PSI_MAX, PSI_MAX))
            hterm = h_times(hm, (ddqd[0] - psi[0], ddqd[1] - psi[1]))  # + H (qd'' - Psi)
        else:
            hd = h_times(hm, ddqd)
            hterm = (-hd[0], -hd[1])  # - H qd''
        u = tuple(
            -LAMBDA * s[i] - self.k1[i] * s[i]
            - self.k2[i] * abs(s[i]) ** RHO * sat(s[i] / PHI)
            - tau_hat[i] + cq[i] + g[i] + f[i] + hterm[i]
            for i in range(2)
        )
        # Gains (8): explicit Euler after computing u, clamped to [K(0), K_max].
        for i in range(2):
            self.k1[i] = clamp(self.k1[i] + TS * GAMMA1 * abs(s[i]), K1_0, K_MAX)
            self.k2[i] = clamp(self.k2[i] + TS * GAMMA2 * abs(s[i]) ** RHO, K2_0, K_MAX)
        return u


class Agitsmc:
    """AGITSMC reconstruction of SPEC section 5."""

    def __init__(self):
        self.integral = [0.0, 0.0]   # integral_0^t w dt, explicit Euler
        self.k_hat = [0.0, 0.0]
        self.sigma0 = None

    def step(self, t, q, dq):
        qd, dqd, ddqd = reference(t)
        e1 = (q[0] - qd[0], q[1] - qd[1])
        e2 = (dq[0] - dqd[0], dq[1] - dqd[1])
        w = tuple(
            AK2 * (sig(e1[i], GAMMA3) + sig(e1[i], GAMMA4)) + AK3 * sig(e2[i], GV)
            for i in range(2)
        )
        sigma = tuple(e2[i] + self.integral[i] for i in range(2))
        if self.sigma0 is None:
            self.sigma0 = (e2[0], e2[1])  # sigma(0) = e2(0)
        decay = math.exp(-BETA * t)
        s = tuple(sigma[i] - self.sigma0[i] * decay for i in range(2))

        hm = inertia(q)
        cq = coriolis_times_dq(q, dq)
        g = gravity(q)
        f = friction(dq)
        v = tuple(ddqd[i] - w[i] - BETA * self.sigma0[i] * decay for i in range(2))
        hv = h_times(hm, v)
        u = tuple(
            cq[i] + g[i] + f[i] + hv[i] - AK1 * s[i] - self.k_hat[i] * sat(s[i] / A_PHI)
            for i in range(2)
        )
        # Updates after computing u_k (u_k uses K_hat_k and integral_k).
        for i in range(2):
            self.integral[i] = self.integral[i] + TS * w[i]
            self.k_hat[i] = clamp(self.k_hat[i] + TS * A_GAMMA_K * abs(s[i]), 0.0, A_K_MAX)
        return u


def make_controller(name):
    if name == "ofastsmc-paper":
        return Ofastsmc(corrected=False)
    if name == "ofastsmc-corrected":
        return Ofastsmc(corrected=True)
    if name == "agitsmc":
        return Agitsmc()
    raise ValueError("unknown controller %r (expected one of %s)" % (name, ", ".join(CONTROLLERS)))


# ---------------------------------------------------------------------------
# Sampled loop (section 3)
# ---------------------------------------------------------------------------

def simulate(name):
    """Return a list of rows (t, q1, q2, dq1, dq2, u1, u2), k = 0..N_SAMPLES."""
    ctrl = make_controller(name)
    x = (0.0, 0.0, 0.0, 0.0)
    rows = []
    for k in range(N_SAMPLES + 1):
        t_k = k * TS
        q = (x[0], x[1])
        dq = (x[2], x[3])
        u = ctrl.step(t_k, q, dq)
        rows.append((t_k, x[0], x[1], x[2], x[3], u[0], u[1]))
        if k == N_SAMPLES:
            break  # the command at t = T is logged, not applied
        if t_k > FAULT_T:
            tau_f = (FAULT_GAIN[0] * u[0], FAULT_GAIN[1] * u[1])
        else:
            tau_f = (0.0, 0.0)
        tau = (u[0] + tau_f[0], u[1] + tau_f[1])
        x = integrate_sample(t_k, x, tau)
    return rows


HEADER = "t,q_1,q_2,dq_1,dq_2,u_1,u_2"


def write_csv(rows, path, every=1):
    with open(path, "w", newline="") as fh:
        fh.write(HEADER + "\n")
        for k, row in enumerate(rows):
            if k % every == 0:
                fh.write(",".join(repr(v) for v in row) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controller", choices=CONTROLLERS)
    ap.add_argument("--out", help="output CSV file")
    ap.add_argument("--every", type=int, default=1,
                    help="write only every K-th row (row 0 always written)")
    ap.add_argument("--all", metavar="DIR",
                    help="write DIR/<name>.csv for all three controllers")
    args = ap.parse_args(argv)
    if args.every < 1:
        ap.error("--every must be >= 1")
    if args.all:
        if args.controller or args.out:
            ap.error("--all excludes --controller/--out")
        os.makedirs(args.all, exist_ok=True)
        for name in CONTROLLERS:
            write_csv(simulate(name), os.path.join(args.all, name + ".csv"), args.every)
        return 0
    if not args.controller or not args.out:
        ap.error("need --controller NAME --out FILE, or --all DIR")
    write_csv(simulate(args.controller), args.out, args.every)
    return 0


if __name__ == "__main__":
    sys.exit(main())
