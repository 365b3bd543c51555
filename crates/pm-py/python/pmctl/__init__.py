"""pmctl: real-time control of pneumatic-muscle robots.

Models (muscle, hanging mass, one-joint limb, two-joint arm), the dissertation's
controllers (state feedback, SMC, fuzzy SMC, integral SMC, PID) and the closed loop, all
computed in Rust; results come back as numpy arrays.

>>> import pmctl
>>> r = pmctl.simulate("ch7-circle", duration=1.0)
>>> r.theta.shape
(100, 2)
"""

from ._pmctl import (
    Arm2,
    FsmcController,
    HangingMass,
    IsmcController,
    Muscle,
    OneJointLimb,
    PidController,
    PmctlError,
    Smc1Controller,
    SmcController,
    StateFeedbackController,
    __version__,
    controllers,
    fuzzy_bandwidth,
    scenario_parameters,
    scenario_toml,
    scenarios,
)
from ._result import Result, SweepResult
from ._api import simulate, sweep

__all__ = [
    "__version__",
    "PmctlError",
    "scenarios",
    "controllers",
    "scenario_toml",
    "scenario_parameters",
    "simulate",
    "sweep",
    "Result",
    "SweepResult",
    "fuzzy_bandwidth",
    "Muscle",
    "HangingMass",
    "OneJointLimb",
    "Arm2",
    "SmcController",
    "FsmcController",
    "IsmcController",
    "Smc1Controller",
    "PidController",
    "StateFeedbackController",
]
