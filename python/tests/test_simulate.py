"""`simulate`: inputs (path, TOML text, Scenario, Controller), output layout,
scenario errors, and the GIL released while the closed loop runs."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import ofastsmc
from conftest import PAPER


def test_toml_text_path_and_scenario_give_the_same_run():
    text = PAPER.read_text()
    a = ofastsmc.simulate(str(PAPER), "agitsmc")["log"]
    b = ofastsmc.simulate(text, "agitsmc")["log"]
    c = ofastsmc.simulate(ofastsmc.Scenario(PAPER), "agitsmc")["log"]
    for k in a:
        assert np.array_equal(a[k], b[k]) and np.array_equal(a[k], c[k])


def test_result_layout_and_frame():
    r = ofastsmc.simulate(PAPER, "ofastsmc-digital")
    assert r["controller"] == "ofastsmc-digital" and r["scenario"] == "paper"
    assert r["scalar"] == "f64" and r["diverged"] is None
    assert r["log"]["t"][-1] == 10.0 and r["log"]["status"].dtype == np.uint8
    assert set(r["metrics"]) == {"joint_1", "joint_2"}
    pandas = pytest.importorskip("pandas")
    assert isinstance(r["frame"], pandas.DataFrame)
    assert list(r["frame"].columns) == list(r["log"])


def test_invalid_scenario_names_key_and_line():
    with pytest.raises(ValueError, match=r"line 2: key `ofastsmc.rho`"):
        ofastsmc.simulate("[ofastsmc]\nrho = 2.0\n", "ofastsmc-paper")
    with pytest.raises(ValueError, match="cannot read"):
        ofastsmc.simulate("no/such/file.toml", "pid")


def test_controller_object_must_match_the_scenarios_sample_time():
    with pytest.raises(ValueError, match=r"`ts` = 0.002 differs from the scenario's"):
        ofastsmc.simulate(PAPER, ofastsmc.Controller("pid", ts=2e-3))


def test_controller_object_runs_fresh_with_its_own_parameters():
    c = ofastsmc.Controller("smc", k=30.0)
    c.step(0.0, [1, 1], [0, 0], [0, 0], [0, 0], [0, 0])  # state it must not carry over
    a = ofastsmc.simulate(PAPER, c)["log"]["u_1"]
    b = ofastsmc.simulate("[smc]\nk = 30.0\n", "smc")["log"]["u_1"]
    assert np.array_equal(a, b)
    assert not np.array_equal(a, ofastsmc.simulate(PAPER, "smc")["log"]["u_1"])


def test_simulate_releases_the_gil():
    # A 60 s run takes several times longer than Python's 5 ms switch
    # interval; if the GIL were held throughout, this thread could not run
    # at all until it ended. It must keep running: the longest gap between
    # its iterations stays well below the run's duration.
    long_run = "[timing]\nduration = 60.0\n"
    done = threading.Event()
    span = []

    def worker():
        t0 = time.perf_counter()
        ofastsmc.simulate(long_run, "pid")
        span.append(time.perf_counter() - t0)
        done.set()

    th = threading.Thread(target=worker)
    last, gap = time.perf_counter(), 0.0
    th.start()
    while not done.is_set():
        now = time.perf_counter()
        gap = max(gap, now - last)
        last = now
    th.join()
    assert gap < 0.5 * span[0], (gap, span[0])
