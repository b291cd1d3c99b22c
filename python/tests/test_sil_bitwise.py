"""`simulate` gives the very same numbers as `cargo xtask sil`: every column
of every controller's CSV, bit for bit, and the metrics of metrics.json."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import ofastsmc
from conftest import PAPER


def read_csv(path):
    """The CSV's columns. Rust prints each f64 in its shortest round-trip
    form, which Python's float() parses back to the same bits."""
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:] if line]
    return {
        name: np.array([int(r[i]) if name == "status" else float(r[i]) for r in rows])
        for i, name in enumerate(header)
    }


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize("controller", ofastsmc.controllers())
def test_simulate_log_equals_sil_csv_bit_for_bit(sil, controller):
    scalar, directory = sil
    csv = read_csv(directory / f"{controller}.csv")
    log = ofastsmc.simulate(str(PAPER), controller, scalar)["log"]
    assert list(log) == list(csv), "columns and their order are the CSV's"
    for name, column in csv.items():
        assert len(log[name]) == len(column) == 10001, name
        if name == "status":
            assert np.array_equal(log[name], column), name
        else:
            diff = np.flatnonzero(bits(log[name]) != bits(column))
            assert diff.size == 0, f"{name}: first differing row {diff[:1]}"


def same(a, b):
    """Equal floats, NaN equal to NaN; JSON has no NaN (serde_json writes null)."""
    if b is None:
        return a is None or (isinstance(a, float) and math.isnan(a))
    return a == b


@pytest.mark.parametrize("controller", ofastsmc.controllers())
def test_simulate_metrics_equal_sil_metrics_json(sil, controller):
    scalar, directory = sil
    expected = json.loads((directory / "metrics.json").read_text())["controllers"][controller]
    metrics = ofastsmc.simulate(str(PAPER), controller, scalar)["metrics"]
    for joint in ("joint_1", "joint_2"):
        assert set(metrics[joint]) == set(expected[joint])
        for key, value in expected[joint].items():
            assert same(metrics[joint][key], value), f"{joint}.{key}"
