"""The OFASTSMC controllers, their baselines and the closed-loop simulator of
the paper's 2-DOF arm, from Python: the very same Rust ``step`` as the
project's simulator and firmware (PyO3 bindings of ``controller-core`` and
``plant-sim``).

- :class:`Controller`: any controller of the registry (:func:`controllers`),
  built with keyword parameters (defaults: the Rust ``Default``, the paper's
  values), stepped with numpy arrays.
- :func:`simulate`: a scenario's whole closed loop in Rust; the log as numpy
  arrays (and a pandas DataFrame when pandas is installed) and the metrics.
- :class:`Scenario`: a scenario's reference, disturbance and faults, to
  drive a simulator of your own (MuJoCo, ...).

Example::

    import ofastsmc
    r = ofastsmc.simulate("scenarios/paper.toml", "ofastsmc-digital")
    print(r["metrics"]["joint_1"]["e_max_1s"])
"""

from __future__ import annotations

from typing import Any

from . import _ofastsmc
from ._ofastsmc import (
    GAIN_LIMIT,
    NONFINITE_INPUT,
    NONFINITE_OUTPUT,
    SATURATED,
    Controller,
    FaultModel,
    Scenario,
    StepOutput,
    controllers,
)

__all__ = [
    "Controller",
    "FaultModel",
    "Scenario",
    "StepOutput",
    "controllers",
    "defaults",
    "simulate",
    "NONFINITE_INPUT",
    "NONFINITE_OUTPUT",
    "SATURATED",
    "GAIN_LIMIT",
]


def defaults(controller: str) -> dict[str, Any]:
    """The default parameters of ``controller`` (the Rust ``Default``), as a
    dict of the keywords :class:`Controller` accepts."""
    return Controller(controller).params


def simulate(scenario: Any, controller: Any, scalar: str | None = None) -> dict[str, Any]:
    """Runs ``scenario``'s whole closed loop in Rust with ``controller`` (a run
    id or a :class:`Controller`), the GIL released.

    ``scenario`` is a path, TOML text or a :class:`Scenario`; ``scalar`` is
    ``"f64"`` (default) or ``"f32"``. Returns a dict with ``log`` (column
    name -> numpy array, the columns of ``cargo xtask sil``'s CSV),
    ``metrics`` (``joint_1``, ``joint_2``; SPEC section 6, computed by
    plant-sim as ``cargo xtask sil`` does), ``windows``, ``diverged``,
    ``controller``, ``scenario``, ``scalar``, and ``frame``: the log as a
    pandas DataFrame (sharing the arrays' memory) when pandas is installed,
    else None.
    """
    result = _ofastsmc.simulate(scenario, controller, scalar)
    try:
        import pandas
    except ImportError:
        result["frame"] = None
    else:
        # The frame's columns share memory with the log's arrays.
        result["frame"] = pandas.DataFrame(result["log"], copy=False)
    return result
