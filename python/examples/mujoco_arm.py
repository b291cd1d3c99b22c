"""The controller driving a MuJoCo model of the paper's arm, against the
project's own plant on the same scenario.

    python python/examples/mujoco_arm.py [--controller ofastsmc-digital] [--out DIR]

Both runs use the same Rust controller (`ofastsmc.Controller`), the same
reference, disturbance (38) and fault (39) (`ofastsmc.Scenario`: the
project's own functions). The project's plant is `ofastsmc.simulate` (RK4,
10 sub-steps per sample, the disturbance evaluated at every RK4 stage);
MuJoCo's is paper_arm.xml (RK4 at the same 0.1 ms step; the disturbance
is held over each MuJoCo step at its midpoint value, since MuJoCo's
applied force is constant within a step). Writes mujoco_vs_plant.png and
prints the largest difference of the tracking errors.

Measured (MuJoCo 4.1): `ofastsmc-digital` 1.0e-9 rad, `agitsmc` 2.0e-9,
`pid` 4.2e-10 (rounding and the held disturbance; sampling it at the start
of each step instead of the midpoint changes nothing visible); with
`--integrator Euler` (MuJoCo's default, damping implicit) 2.2e-4 rad. The
printed law `ofastsmc-paper` differs by 2.4e-4 rad even with RK4: its
torque chatters (its observer (7) differentiates s), which amplifies the
1e-9 differences into differences of the chattering itself (93 N m).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np

import ofastsmc

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PAPER = ROOT / "scenarios" / "paper.toml"


def check_model(model: mujoco.MjModel, plant: dict) -> None:
    """The MJCF is the scenario's arm (masses, lengths, damping, gravity)."""
    b1, b2 = model.body("link1").id, model.body("link2").id
    assert np.isclose(model.body_mass[b1], plant["m1"]) and np.isclose(model.body_mass[b2], plant["m2"])
    assert np.isclose(-model.body_ipos[b1][2], plant["l1"]) and np.isclose(-model.body_ipos[b2][2], plant["l2"])
    assert np.isclose(-model.body_pos[b2][2], plant["l1"])
    assert np.allclose(model.dof_damping, plant["fv"])
    assert np.isclose(-model.opt.gravity[2], plant["g"])


def run_mujoco(
    controller: str, scenario: ofastsmc.Scenario, integrator: str = "RK4", hold: float = 0.5
) -> dict[str, np.ndarray]:
    """`integrator`: MuJoCo's (the MJCF's RK4, or Euler, implicitfast, ...);
    `hold`: where in each MuJoCo step the disturbance is sampled (0 start,
    0.5 midpoint)."""
    model = mujoco.MjModel.from_xml_path(str(HERE / "paper_arm.xml"))
    check_model(model, scenario.plant)
    model.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = scenario.initial
    ctl = ofastsmc.Controller(controller)
    faults = scenario.faults()
    ts, n = scenario.ts, scenario.intervals
    substeps = round(ts / model.opt.timestep)
    assert substeps == scenario.substeps, "MJCF timestep must be Ts / substeps"
    h = ts / substeps
    t = np.arange(n + 1) * ts
    e = np.empty((n + 1, 2))
    u_log = np.empty((n + 1, 2))
    for k in range(n + 1):
        tk = k * ts
        qd, dqd, ddqd = scenario.reference(tk)
        u = ctl.step(tk, data.qpos.copy(), data.qvel.copy(), qd, dqd, ddqd).torque
        e[k] = data.qpos - qd
        u_log[k] = u
        if k == n:
            break
        held = u + faults.torque(tk, u)
        for i in range(substeps):
            data.qfrc_applied[:] = held + scenario.disturbance(tk + (i + hold) * h)
            mujoco.mj_step(model, data)
    return {"t": t, "e": e, "u": u_log}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--controller", default="ofastsmc-digital")
    ap.add_argument("--out", type=Path, default=ROOT / "target" / "examples")
    ap.add_argument("--integrator", default="RK4", help="MuJoCo integrator: RK4 (as the MJCF), Euler, implicitfast")
    ap.add_argument("--hold", type=float, default=0.5,
                    help="sample the disturbance at this fraction of each MuJoCo step (0.5: midpoint)")
    args = ap.parse_args()
    scenario = ofastsmc.Scenario(PAPER)
    mj = run_mujoco(args.controller, scenario, args.integrator, args.hold)
    log = ofastsmc.simulate(scenario, args.controller)["log"]
    own = np.column_stack([log["e_1"], log["e_2"]])
    u_own = np.column_stack([log["u_1"], log["u_2"]])
    diff = np.abs(mj["e"] - own)
    late = mj["t"] >= 1.0
    print(
        f"{args.controller} on {scenario.name}: MuJoCo {mujoco.__version__} ({args.integrator}, "
        f"disturbance at {args.hold} of each step) against the project's plant"
    )
    for j in range(2):
        print(
            f"  joint {j + 1}: max |e_mujoco - e_plant| = {diff[:, j].max():.3e} rad "
            f"(max |e| = {np.abs(own[:, j]).max():.3e}); for t >= 1 s: {diff[late, j].max():.3e} rad "
            f"(max |e| there = {np.abs(own[late, j]).max():.3e}); "
            f"max |u_mujoco - u_plant| = {np.abs(mj['u'][:, j] - u_own[:, j]).max():.3e} N m"
        )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for j in range(2):
        ax[j].plot(mj["t"], own[:, j], label="project plant (plant-sim)")
        ax[j].plot(mj["t"], mj["e"][:, j], "--", label="MuJoCo (paper_arm.xml)")
        ax[j].set_ylabel(f"joint {j + 1}: q - qd (rad)")
        ax[j].legend()
    for j in range(2):
        ax[2].semilogy(mj["t"], np.maximum(diff[:, j], 1e-18), label=f"joint {j + 1}")
    ax[2].set_ylabel("|e_MuJoCo - e_plant| (rad)")
    ax[2].set_xlabel("t (s)")
    ax[2].legend()
    fig.suptitle(f"{args.controller}: MuJoCo arm against the project's plant, paper scenario")
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "mujoco_vs_plant.png"
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
