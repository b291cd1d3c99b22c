"""Type stubs of the extension module ``ofastsmc._ofastsmc`` (PyO3).

The keyword defaults (``...`` here) are the Rust ``Default``s, the paper's
values of SPEC (the same as ``scenarios/paper.toml``): see
``ofastsmc.defaults(controller)``. tests/test_stubs.py checks that every
overload lists exactly the keywords the Rust parameter struct has.
"""

from __future__ import annotations

import os
from typing import Any, Literal, Sequence, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

Scalar = Literal["f32", "f64"]
RunId = Literal["ofastsmc-paper", "ofastsmc-corrected", "ofastsmc-eso", "ofastsmc-digital", "agitsmc", "pid", "computed-torque", "smc", "sta"]
Vector = Union[npt.NDArray[np.float64], Sequence[float]]

NONFINITE_INPUT: int
"""A measurement or reference was NaN or infinite: zero torque, state untouched."""
NONFINITE_OUTPUT: int
"""The torque would not be finite: zero torque, state untouched."""
SATURATED: int
"""At least one joint's torque was clipped to ``torque_limit``."""
GAIN_LIMIT: int
"""At least one adaptive gain is at ``k_max``."""

class Model(TypedDict, total=False):
    """The nominal arm (SPEC section 1); missing keys keep their defaults."""

    m1: float
    m2: float
    l1: float
    l2: float
    g: float
    fv: Sequence[float]

def controllers() -> list[RunId]:
    """The ids of every controller of the registry, in report order."""

class StepOutput:
    """The result of one step (float64 arrays, one entry per joint)."""

    @property
    def torque(self) -> npt.NDArray[np.float64]:
        """Commanded torque ``u_k`` (N m), after the optional torque limit."""
    @property
    def s(self) -> npt.NDArray[np.float64]:
        """Sliding variable ``s``."""
    @property
    def gains(self) -> npt.NDArray[np.float64]:
        """Shape (2, 2): row 0 the first gain (``K1``; AGITSMC ``K_hat``), row 1 ``K2``."""
    @property
    def gain1(self) -> npt.NDArray[np.float64]:
        """First adaptive gain."""
    @property
    def gain2(self) -> npt.NDArray[np.float64]:
        """Second adaptive gain (0 for the controllers without one)."""
    @property
    def tau_hat(self) -> npt.NDArray[np.float64]:
        """Observer estimate of the lumped disturbance (N m)."""
    @property
    def e1(self) -> npt.NDArray[np.float64]:
        """Position error ``q - qd``."""
    @property
    def e2(self) -> npt.NDArray[np.float64]:
        """Velocity error ``q' - qd'``."""
    @property
    def exponents(self) -> npt.NDArray[np.float64]:
        """Shape (2, 2): row 0 ``p1``, row 1 ``p2`` (OFASTSMC)."""
    @property
    def terms(self) -> npt.NDArray[np.float64]:
        """Shape (4, 2): equivalent, linear, switching, observer terms."""
    @property
    def status(self) -> int:
        """Status flags: ``NONFINITE_INPUT | NONFINITE_OUTPUT | SATURATED | GAIN_LIMIT``."""
    @property
    def fault(self) -> bool:
        """``True`` when the step returned the safe zero torque."""

class Controller:
    """One controller of the registry; see ``help(ofastsmc.Controller)``.

    Invalid values raise ``ValueError`` with the Rust error's text (field
    and range); unknown keywords and wrong types raise ``TypeError``.
    """

    @overload
    def __init__(
        self,
        controller: Literal["ofastsmc-paper", "ofastsmc-corrected", "ofastsmc-eso", "ofastsmc-digital"],
        *,
        scalar: Scalar = "f64",
        model: Model | None = None,
        ts: float = ...,
        lambda_: float = ...,
        alpha1: float = ...,
        alpha2: float = ...,
        rho: float = ...,
        gamma1: float = ...,
        gamma2: float = ...,
        kappa1: float = ...,
        kappa2: float = ...,
        phi: float = ...,
        k1_0: float = ...,
        k2_0: float = ...,
        k_max: float = ...,
        lambda0: float = ...,
        dead_zone: float = ...,
        eps: float = ...,
        psi_max: float = ...,
        eso_omega: float = ...,
        eso_rate_bound: float = ...,
        loop_gain_bound: float = ...,
        torque_limit: float | None = ...,
        torque_ripple: float = ...,
        velocity_bound: float = ...,
        observer_bound: float = ...,
        reach_bound: float = ...,
        inertia_uncertainty: float = ...,
    ) -> None: ...  # OFASTSMC (law and observer chosen by the id)
    @overload
    def __init__(
        self,
        controller: Literal["agitsmc"],
        *,
        scalar: Scalar = "f64",
        model: Model | None = None,
        ts: float = ...,
        beta: float = ...,
        k1: float = ...,
        k2: float = ...,
        k3: float = ...,
        gamma3: float = ...,
        gamma4: float = ...,
        phi: float = ...,
        gamma_k: float = ...,
        k_max: float = ...,
        torque_limit: float | None = ...,
    ) -> None: ...  # AGITSMC
    @overload
    def __init__(
        self,
        controller: Literal["pid"],
        *,
        scalar: Scalar = "f64",
        model: Model | None = None,
        ts: float = ...,
        kp: float = ...,
        ki: float = ...,
        kd: float = ...,
        integral_limit: float = ...,
        torque_limit: float | None = ...,
    ) -> None: ...  # PID with gravity compensation
    @overload
    def __init__(
        self,
        controller: Literal["computed-torque"],
        *,
        scalar: Scalar = "f64",
        model: Model | None = None,
        ts: float = ...,
        kp: float = ...,
        kd: float = ...,
        torque_limit: float | None = ...,
    ) -> None: ...  # computed-torque control
    @overload
    def __init__(
        self,
        controller: Literal["smc"],
        *,
        scalar: Scalar = "f64",
        model: Model | None = None,
        ts: float = ...,
        lambda_: float = ...,
        k: float = ...,
        phi: float = ...,
        torque_limit: float | None = ...,
    ) -> None: ...  # boundary-layer SMC
    @overload
    def __init__(
        self,
        controller: Literal["sta"],
        *,
        scalar: Scalar = "f64",
        model: Model | None = None,
        ts: float = ...,
        lambda_: float = ...,
        k1: float = ...,
        k2: float = ...,
        torque_limit: float | None = ...,
    ) -> None: ...  # super-twisting algorithm
    def step(
        self, t: float, q: Vector, dq: Vector, qd: Vector, dqd: Vector, ddqd: Vector
    ) -> StepOutput:
        """One control step at sample time ``t`` (s)."""
    def reset(self) -> None:
        """Returns the controller to its initial state."""
    def set_params(self, **params: Any) -> None:
        """Validates the new parameters whole and rebuilds the controller
        (its state starts over); on error nothing changes."""
    @property
    def params(self) -> dict[str, Any]:
        """The parameters in use (``ts``, ``law``, ``observer``, ``model`` included)."""
    @property
    def name(self) -> RunId:
        """The run id."""
    @property
    def scalar(self) -> Scalar:
        """``"f32"`` or ``"f64"``."""
    @property
    def sample_time(self) -> float:
        """The sample time ``Ts`` (s)."""

class FaultModel:
    """A scenario's actuator faults (stateful)."""

    def torque(self, t_k: float, u: Vector) -> npt.NDArray[np.float64]:
        """Fault torque over the interval starting at ``t_k`` for the held command ``u``."""

class Scenario:
    """A scenario file: reference, disturbance and faults as the project's plant sees them."""

    def __init__(self, scenario: str | os.PathLike[str]) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def ts(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def substeps(self) -> int: ...
    @property
    def intervals(self) -> int: ...
    @property
    def plant(self) -> dict[str, Any]: ...
    @property
    def initial(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def reference(
        self, t: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``(qd, dqd, ddqd)`` at ``t``."""
    def disturbance(self, t: float) -> npt.NDArray[np.float64]:
        """``tau_d(t)`` (N m), a continuous plant input."""
    def faults(self) -> FaultModel:
        """A fresh instance of the scenario's actuator faults."""

def simulate(
    scenario: str | os.PathLike[str] | Scenario,
    controller: RunId | Controller,
    scalar: Scalar | None = None,
) -> dict[str, Any]:
    """The whole closed loop in Rust (GIL released): ``log``, ``metrics``, ..."""
