"""Keyword parameters: the defaults are the Rust `Default`s (those of
scenarios/paper.toml), and an invalid value raises ValueError with the Rust
error's text, naming the field and its range."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ofastsmc
from conftest import PAPER

IDS = ofastsmc.controllers()


def float_fields(controller):
    """Every float parameter of `controller`, `torque_limit` included."""
    p = ofastsmc.defaults(controller)
    return [k for k, v in p.items() if isinstance(v, float) or k == "torque_limit"]


def kw(field):
    return "lambda_" if field == "lambda" else field


def test_every_run_id_is_a_controller():
    assert IDS == ["ofastsmc-paper", "ofastsmc-corrected", "ofastsmc-eso", "ofastsmc-digital",
                   "agitsmc", "pid", "computed-torque", "smc", "sta"]


@pytest.mark.parametrize("controller", IDS)
def test_defaults_run_the_paper_scenario(controller):
    # The paper scenario spells out every default, so a Controller built
    # with no keyword runs exactly as the run id does.
    a = ofastsmc.simulate(PAPER, controller)["log"]["u_1"]
    b = ofastsmc.simulate(PAPER, ofastsmc.Controller(controller))["log"]["u_1"]
    assert np.array_equal(a, b)


@pytest.mark.parametrize("controller", IDS)
def test_a_nonfinite_value_of_any_field_raises_value_error_naming_it(controller):
    for field in float_fields(controller):
        with pytest.raises(ValueError) as e:
            ofastsmc.Controller(controller, **{kw(field): math.nan})
        assert f"`{field}`" in str(e.value), (field, str(e.value))
        assert "must be in" in str(e.value)


@pytest.mark.parametrize("controller", IDS)
def test_a_negative_sample_time_names_ts_and_its_range(controller):
    with pytest.raises(ValueError, match=r"`ts` = -0.001 is not allowed: must be in \(0, inf\)"):
        ofastsmc.Controller(controller, ts=-1e-3)


def test_out_of_range_values_name_field_and_range():
    with pytest.raises(ValueError, match=r"ofastsmc-paper: `rho` = 1 is not allowed: must be in \(0, 1\)"):
        ofastsmc.Controller("ofastsmc-paper", rho=1.0)
    with pytest.raises(ValueError, match=r"`gamma1` = -1 is not allowed: must be in \[0, inf\)"):
        ofastsmc.Controller("ofastsmc-digital", gamma1=-1.0)
    with pytest.raises(ValueError, match=r"`model.m2` = 0 is not allowed: must be in \(0, inf\)"):
        ofastsmc.Controller("agitsmc", model={"m2": 0.0})
    with pytest.raises(ValueError, match=r"`torque_limit` = -5 is not allowed"):
        ofastsmc.Controller("sta", torque_limit=-5.0)


def test_unknown_keywords_and_wrong_types_raise_type_error():
    with pytest.raises(TypeError, match="unknown field `kq`"):
        ofastsmc.Controller("pid", kq=1.0)
    with pytest.raises(TypeError, match="`law` is chosen by the controller id"):
        ofastsmc.Controller("ofastsmc-paper", law="corrected")
    with pytest.raises(TypeError):
        ofastsmc.Controller("pid", kp="fast")
    with pytest.raises(ValueError, match="unknown controller `ofast`"):
        ofastsmc.Controller("ofast")
    with pytest.raises(ValueError, match="scalar"):
        ofastsmc.Controller("pid", scalar="f16")


def test_keywords_override_the_defaults_and_show_in_params():
    c = ofastsmc.Controller("ofastsmc-corrected", lambda_=12.0, torque_limit=80, model={"m2": 2.0})
    p = c.params
    assert p["lambda"] == 12.0 and p["torque_limit"] == 80.0
    assert p["law"] == "corrected" and p["observer"] == "paper"
    assert p["model"]["m2"] == 2.0 and p["model"]["m1"] == 0.5
    assert ofastsmc.defaults("ofastsmc-corrected")["lambda"] == 10.0


def test_set_params_revalidates_rebuilds_and_keeps_the_old_on_error():
    c = ofastsmc.Controller("ofastsmc-digital")
    c.set_params(lambda_=15.0)
    assert c.params["lambda"] == 15.0
    with pytest.raises(ValueError, match="`alpha1`"):
        c.set_params(alpha1=-2.0)
    assert c.params["lambda"] == 15.0 and c.params["alpha1"] == 5.0
    # Rebuilt with the new parameters: the same as constructed with them.
    z = np.zeros(2)
    r = np.array([0.2, -0.1])
    fresh = ofastsmc.Controller("ofastsmc-digital", lambda_=15.0)
    assert np.array_equal(c.step(0.0, r, z, z, z, z).torque, fresh.step(0.0, r, z, z, z, z).torque)
    c.set_params(torque_limit=None)
    assert c.params["torque_limit"] is None
