"""`Controller.step` from Python equals the Rust closed loop's step bit for
bit: stepping a fresh controller on the inputs recorded in `simulate`'s log
(the paper scenario has no measurement noise, so the logged true state is
what the controller saw; the reference comes from `Scenario.reference`, the
closed loop's own function) gives the logged torque, s, gains, tau_hat and
status at every one of the 10 001 samples."""

from __future__ import annotations

import numpy as np
import pytest

import ofastsmc
from conftest import PAPER


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("scalar", ["f64", "f32"])
@pytest.mark.parametrize("controller", ofastsmc.controllers())
def test_python_step_equals_rust_step_on_recorded_inputs(controller, scalar):
    scenario = ofastsmc.Scenario(PAPER)
    log = ofastsmc.simulate(scenario, controller, scalar)["log"]
    c = ofastsmc.Controller(controller, scalar=scalar)
    n = len(log["t"])
    got = {k: np.empty((n, 2)) for k in ("u", "s", "tau_hat", "k1", "k2")}
    status = np.empty(n, dtype=np.uint8)
    for k in range(n):
        t = log["t"][k]
        qd, dqd, ddqd = scenario.reference(t)
        # The recorded reference is the one stepped on.
        assert qd[0] == log["qd_1"][k] and dqd[1] == log["dqd_2"][k]
        q = np.array([log["q_1"][k], log["q_2"][k]])
        dq = np.array([log["dq_1"][k], log["dq_2"][k]])
        out = c.step(t, q, dq, qd, dqd, ddqd)
        got["u"][k] = out.torque
        got["s"][k] = out.s
        got["tau_hat"][k] = out.tau_hat
        gains = out.gains
        got["k1"][k] = gains[0]
        got["k2"][k] = gains[1]
        status[k] = out.status
    for name, value in got.items():
        for j in range(2):
            logged = log[f"{name}_{j + 1}"]
            diff = np.flatnonzero(bits(value[:, j]) != bits(logged))
            assert diff.size == 0, f"{name}_{j + 1}: first differing sample {diff[:1]}"
    assert np.array_equal(status, log["status"])


@pytest.mark.parametrize("controller", ofastsmc.controllers())
def test_reset_replays_the_same_steps(controller):
    c = ofastsmc.Controller(controller)
    scenario = ofastsmc.Scenario(PAPER)
    q = np.array([0.1, -0.2])
    dq = np.array([0.3, 0.05])

    def run():
        return [c.step(k * 1e-3, q, dq, *scenario.reference(k * 1e-3)).torque for k in range(50)]

    first = run()
    c.reset()
    assert all(np.array_equal(a, b) for a, b in zip(first, run()))


@pytest.mark.parametrize("controller", ofastsmc.controllers())
def test_nonfinite_input_gives_zero_torque_and_the_fault_flag(controller):
    c = ofastsmc.Controller(controller)
    z = np.zeros(2)
    before = c.step(0.0, z, z, np.array([0.1, 0.1]), z, z).torque
    c.reset()
    out = c.step(0.0, np.array([np.nan, 0.0]), z, z, z, z)
    assert out.status & ofastsmc.NONFINITE_INPUT and out.fault
    assert np.array_equal(out.torque, np.zeros(2))
    # The state was left untouched: the next step is the first step.
    assert np.array_equal(c.step(0.0, z, z, np.array([0.1, 0.1]), z, z).torque, before)


def test_step_accepts_sequences_and_rejects_wrong_lengths():
    c = ofastsmc.Controller("pid")
    a = c.step(0.0, [0.1, 0.2], [0, 0], [0, 0], [0, 0], [0, 0]).torque
    c.reset()
    b = c.step(0.0, np.array([0.1, 0.2]), *[np.zeros(2)] * 4).torque
    assert np.array_equal(a, b)
    with pytest.raises(ValueError, match="`dq` has 3 elements"):
        c.step(0.0, np.zeros(2), np.zeros(3), np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(TypeError, match="`q`"):
        c.step(0.0, "ab", np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2))
