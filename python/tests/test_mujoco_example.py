"""The MuJoCo example's agreement with the project's plant (README, "From
Python"): the same controller on paper_arm.xml and on plant-sim."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import ofastsmc
from conftest import PAPER

pytest.importorskip("mujoco")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import mujoco_arm  # noqa: E402


def tracking_difference(controller, integrator):
    scenario = ofastsmc.Scenario(PAPER)
    mj = mujoco_arm.run_mujoco(controller, scenario, integrator)
    log = ofastsmc.simulate(scenario, controller)["log"]
    own = np.column_stack([log["e_1"], log["e_2"]])
    return np.abs(mj["e"] - own).max()


def test_mujoco_rk4_arm_tracks_as_the_projects_plant():
    # Measured 1.0e-9 rad (MuJoCo 4.1, peak error 1 rad): the two RK4
    # integrations at the same step differ only in rounding and in the
    # disturbance, held at its midpoint over each MuJoCo step instead of
    # evaluated at each RK4 stage. The bound leaves 10x for other MuJoCo
    # versions and platforms.
    assert tracking_difference("ofastsmc-digital", "RK4") < 1e-8


def test_mujoco_euler_integrator_is_the_convention_that_differs():
    # MuJoCo's default (semi-implicit Euler, damping implicit) is first
    # order at h = 0.1 ms: measured 2.2e-4 rad, five orders above RK4's.
    assert tracking_difference("ofastsmc-digital", "Euler") > 1e-5
