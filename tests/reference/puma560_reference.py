#!/usr/bin/env python3
"""PUMA 560 reference dynamics from the Robotics Toolbox for Python.

An independent implementation of the PUMA 560's dynamics for checking
``controller_core::puma560`` (``tests/tests/puma560.rs``): the Toolbox's
``models.DH.Puma560`` (standard DH, parameters of Armstrong, Khatib and
Burdick 1986 as collected by Corke and Armstrong-Helouvry 1994) evaluated
with its own recursive Newton-Euler code at pseudo-random joint states.

Motor terms: the Toolbox model carries, per joint, rotor inertia ``Jm``, gear
ratio ``G``, viscous friction ``B`` and Coulomb friction ``Tc`` (measured at
the motor). Its ``rne`` adds ``Jm G^2 q''`` (armature), ``B G^2 q'`` and
``|G| Tc sign(q')``. The Rust model keeps the first two as joint armature
and viscous friction (same values); it has no Coulomb friction, so this
script sets every link's ``Tc`` to zero before evaluating anything.

Per state (``q`` uniform in [-pi, pi], ``q'`` in [-3, 3] rad/s, ``q''`` in
[-10, 10] rad/s^2, ``tau`` in [-100, 100] N m on joints 1-3 and [-10, 10] N m
on joints 4-6), one CSV row with:

- ``q_i, dq_i, ddq_i, tau_i`` (i = 1..6): the state;
- ``H_ij`` = ``inertia(q)``, ``C_ij`` = ``coriolis(q, q')`` (row-major);
- ``cdq_i`` = ``rne(q, q', 0)`` of the friction-free model without gravity,
  i.e. ``C(q, q') q'`` computed without forming ``C``;
- ``g_i`` = ``gravload(q)``;
- ``rne_i`` = ``rne(q, q', q'')`` (with gravity and viscous friction);
- ``acc_i`` = ``accel(q, q', tau)``, the forward dynamics.

Numbers are printed with ``repr()`` (shortest round-trip). Lines starting
with ``#`` are comments (versions, seed).

Regenerate (needs ``pip install roboticstoolbox-python``; from the
repository root)::

    python3 tests/reference/puma560_reference.py --out tests/reference/puma560.csv
"""

import argparse
import math
import sys

import numpy as np
import roboticstoolbox as rtb

N = 6


def header():
    cols = []
    for name in ("q", "dq", "ddq", "tau"):
        cols += [f"{name}_{i + 1}" for i in range(N)]
    for name in ("H", "C"):
        cols += [f"{name}_{i + 1}{j + 1}" for i in range(N) for j in range(N)]
    for name in ("cdq", "g", "rne", "acc"):
        cols += [f"{name}_{i + 1}" for i in range(N)]
    return cols


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="CSV file to write")
    ap.add_argument("--states", type=int, default=200, help="number of states")
    ap.add_argument("--seed", type=int, default=560, help="numpy random seed")
    args = ap.parse_args()

    robot = rtb.models.DH.Puma560()
    for link in robot.links:
        link.Tc = [0.0, 0.0]  # no Coulomb friction in the model (1)
    free = robot.nofriction(True, True)
    zero = np.zeros(N)
    rng = np.random.default_rng(args.seed)
    tau_max = np.array([100.0, 100.0, 100.0, 10.0, 10.0, 10.0])

    rows = []
    for _ in range(args.states):
        q = rng.uniform(-math.pi, math.pi, N)
        dq = rng.uniform(-3.0, 3.0, N)
        ddq = rng.uniform(-10.0, 10.0, N)
        tau = rng.uniform(-1.0, 1.0, N) * tau_max
        h = robot.inertia(q)
        c = robot.coriolis(q, dq)
        cdq = free.rne(q, dq, zero, gravity=[0.0, 0.0, 0.0])
        g = robot.gravload(q)
        rne = robot.rne(q, dq, ddq)
        acc = robot.accel(q, dq, tau)
        values = [*q, *dq, *ddq, *tau, *h.ravel(), *c.ravel(), *cdq, *g, *rne, *acc]
        rows.append(",".join(repr(float(x)) for x in values))

    with open(args.out, "w", encoding="ascii") as f:
        f.write(
            f"# roboticstoolbox-python {rtb.__version__}, numpy {np.__version__}, "
            f"models.DH.Puma560 with Tc = 0, gravity {[float(x) for x in robot.gravity]}, "
            f"seed {args.seed}\n"
        )
        f.write(",".join(header()) + "\n")
        f.write("\n".join(rows) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
