"""Rust core of pmctl: models, controllers and the closed loop (the extension module)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str
VALID_PRESSURE_RANGE: Tuple[float, float]
MAX_SEED: int
__all__ = [
    '__version__',
    'VALID_PRESSURE_RANGE',
    'MAX_SEED',
    'PmctlError',
    'scenarios',
    'controllers',
    'scenario_toml',
    'scenario_parameters',
    'fuzzy_bandwidth',
    'scenario_descriptions',
    'controller_descriptions',
    'record_schema',
    'forward_kinematics',
    'arm_points',
    'scenario_info',
    'metric_schema',
    'bench_statuses',
    'simulate_bench',
    'muscle_regressors',
    'arm_regressors',
    'claims',
    'tuned_scenarios',
    'tuned_scenario',
    'sweep_chunk',
    'param_sweep_chunk',
    'param_sweep_scenario',
    'scenario_from_toml',
    '_debug_run_checksum',
    'LoadedScenario',
    'Muscle',
    'HangingMass',
    'OneJointLimb',
    'Arm2',
    'SmcController',
    'FsmcController',
    'IsmcController',
    'StaController',
    'Smc1Controller',
    'PidController',
    'StateFeedbackController',
    'StateFeedback2Controller',
]

_ScenarioLike = Union[str, "os.PathLike[str]", Mapping[str, Any], "LoadedScenario"]
_Coefficients = Union[str, Sequence[float], NDArray[np.float64], "Muscle", None]
_Status = Optional[Sequence[Union[bool, str]]]
_F64 = NDArray[np.float64]
_StepResult = Tuple[NDArray[np.float64], Dict[str, Any]]

class PmctlError(ValueError):
    """Every error of pmctl: a refused parameter, an unknown scenario or key, a bad shape."""

def scenarios() -> List[str]: ...
def controllers() -> List[str]: ...
def scenario_toml(scenario: _ScenarioLike) -> str: ...
def scenario_parameters(scenario: _ScenarioLike) -> List[str]: ...
def fuzzy_bandwidth(
    e: ArrayLike,
    *,
    breakpoints: Optional[ArrayLike] = None,
    bandwidths: Optional[ArrayLike] = None,
) -> Tuple[_F64, _F64]: ...
def scenario_descriptions() -> List[Tuple[str, str]]: ...
def controller_descriptions() -> List[Tuple[str, str]]: ...
def record_schema() -> List[Tuple[str, str, str, str, str, str]]: ...
def metric_schema() -> List[Tuple[str, str, str, str]]: ...
def claims() -> List[Dict[str, Any]]: ...
def forward_kinematics(theta: NDArray[np.float64]) -> _F64: ...
def arm_points(theta: NDArray[np.float64]) -> Tuple[_F64, _F64]: ...
def scenario_info(scenario: _ScenarioLike) -> Dict[str, Any]: ...
def bench_statuses(pressure: ArrayLike, deadband: float = 0.0) -> NDArray[np.bool_]: ...
def simulate_bench(
    t: ArrayLike,
    pressure: ArrayLike,
    coefficients: _Coefficients,
    mass: float,
    *,
    gravity: float = 9.81,
    x0: float = 0.0,
    v0: float = 0.0,
    inflating: Optional[ArrayLike] = None,
    deadband: float = 0.0,
    substeps: int = 1,
    precision: str = "f64",
) -> Tuple[_F64, _F64]: ...
def muscle_regressors(pressure: ArrayLike, x: ArrayLike, x_dot: ArrayLike, inflating: ArrayLike) -> _F64: ...
def arm_regressors(theta: ArrayLike, dtheta: ArrayLike, pressure: ArrayLike, inflating: ArrayLike) -> Tuple[_F64, _F64]: ...
def tuned_scenarios() -> List[Tuple[str, str]]: ...
def tuned_scenario(name: str) -> LoadedScenario: ...
def _debug_run_checksum(name: str) -> Dict[str, Any]: ...
def sweep_chunk(
    sc: LoadedScenario,
    spread: float,
    seed: int,
    start: int,
    count: int,
    threads: Optional[int] = None,
    noise_seeds: int = 1,
    include_base: bool = False,
    precision: str = "f64",
) -> Dict[str, Any]: ...
def param_sweep_chunk(
    sc: LoadedScenario,
    keys: List[str],
    values: NDArray[np.float64],
    start: int,
    spread: Optional[float] = None,
    seed: int = 0,
    threads: Optional[int] = None,
) -> Dict[str, Any]: ...
def param_sweep_scenario(
    sc: LoadedScenario, keys: List[str], values: List[float], index: int, spread: Optional[float] = None, seed: int = 0
) -> LoadedScenario: ...
def scenario_from_toml(text: str) -> LoadedScenario: ...

@final
class LoadedScenario:
    @staticmethod
    def load(
        scenario: _ScenarioLike,
        controller: Optional[str] = None,
        noise_dbw: Optional[float] = None,
        seed: Optional[int] = None,
        overrides: Optional[Dict[str, Any]] = None,
        rig: Optional[Dict[str, Any]] = None,
    ) -> LoadedScenario: ...
    @property
    def name(self) -> str: ...
    @property
    def controller(self) -> str: ...
    @property
    def plant(self) -> str: ...
    @property
    def joints(self) -> int: ...
    @property
    def muscles(self) -> int: ...
    def to_toml(self) -> str: ...
    def parameter_paths(self) -> List[str]: ...
    def drawn(
        self, spread: float, seed: int, index: int, noise_seeds: int = 1, include_base: bool = False
    ) -> LoadedScenario: ...
    def run(self, compare_model: bool = False, precision: str = "f64") -> Dict[str, Any]: ...
    def run_metrics(self, precision: str = "f64") -> Dict[str, Any]: ...
    def info(self) -> Dict[str, Any]: ...
    def sweep(
        self,
        spread: float,
        seed: int,
        start: int,
        count: int,
        noise_seeds: int = 1,
        include_base: bool = False,
        precision: str = "f64",
    ) -> Dict[str, Any]: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...

@final
class Muscle:
    def __new__(cls, coefficients: _Coefficients = None) -> Muscle: ...
    @staticmethod
    def names() -> List[str]: ...
    @staticmethod
    def symbols() -> List[str]: ...
    @property
    def coefficients(self) -> _F64: ...
    def force(self, pressure: ArrayLike, x: ArrayLike, x_dot: ArrayLike, inflating: bool = True) -> Any: ...
    def force_per_kpa(self, x: ArrayLike, x_dot: ArrayLike, inflating: bool = True) -> Any: ...

@final
class HangingMass:
    def __new__(cls, mass: float = 91.6, gravity: float = 9.8, coefficients: _Coefficients = None) -> HangingMass: ...
    @property
    def mass(self) -> float: ...
    @property
    def gravity(self) -> float: ...
    @property
    def coefficients(self) -> _F64: ...
    @property
    def equilibrium_offset(self) -> float: ...
    def linearize(self) -> Tuple[_F64, _F64]: ...
    def closed_loop_eigenvalues(self, c: float = 0.1, b0: float = 0.6) -> NDArray[np.complex128]: ...
    def max_stable_mass(self, c: float = 0.1, b0: float = 0.6) -> Optional[float]: ...
    def acceleration(self, x: ArrayLike, x_dot: ArrayLike, pressure: ArrayLike, inflating: bool = True) -> Any: ...

@final
class OneJointLimb:
    def __new__(
        cls,
        mass: float = 14.6,
        pressure_limits: Optional[Sequence[float]] = None,
        nominal_pressure: float = 344.7,
        gravity: float = 9.81,
        coefficients: _Coefficients = None,
    ) -> OneJointLimb: ...
    @property
    def mass(self) -> float: ...
    @property
    def pressure_limits(self) -> Tuple[float, float]: ...
    @property
    def nominal_pressure(self) -> float: ...
    @property
    def inertia(self) -> float: ...
    def affine(self, theta: ArrayLike, dtheta: ArrayLike, status: _Status = None) -> Tuple[Any, Any]: ...
    def qdd(self, theta: ArrayLike, dtheta: ArrayLike, dp: ArrayLike, status: _Status = None) -> Any: ...

@final
class Arm2:
    def __new__(
        cls,
        shoulder: _Coefficients = None,
        elbow: _Coefficients = None,
        pressure_limits: Optional[Sequence[float]] = None,
        nominal_pressures: Optional[Sequence[float]] = None,
    ) -> Arm2: ...
    @staticmethod
    def table3() -> Arm2: ...
    @staticmethod
    def nominal() -> Arm2: ...
    @property
    def nominal_pressures(self) -> _F64: ...
    @property
    def pressure_limits(self) -> _F64: ...
    @property
    def link_lengths(self) -> _F64: ...
    @property
    def coefficients(self) -> _F64: ...
    def forward_dynamics(self, theta: ArrayLike, dtheta: ArrayLike, torque: ArrayLike) -> _F64: ...
    def qdd(self, theta: ArrayLike, dtheta: ArrayLike, dp: ArrayLike, status: _Status = None) -> _F64: ...
    def affine(self, theta: ArrayLike, dtheta: ArrayLike, status: _Status = None) -> Tuple[_F64, _F64]: ...
    def forward_kinematics(self, theta: ArrayLike) -> _F64: ...
    def inverse_kinematics(self, p: ArrayLike) -> _F64: ...
    def jacobian(self, theta: ArrayLike) -> _F64: ...
    def rest_pose(self, start: Optional[ArrayLike] = None) -> Dict[str, Any]: ...
    def equilibrium(self, guess: Optional[ArrayLike] = None) -> Optional[_F64]: ...
    def linearize(
        self,
        theta: ArrayLike,
        dtheta: ArrayLike,
        pressures: Optional[ArrayLike] = None,
        *,
        dp: Optional[ArrayLike] = None,
        status: _Status = None,
    ) -> Tuple[_F64, _F64]: ...

@final
class SmcController:
    def __new__(
        cls,
        *,
        lambda_: Optional[ArrayLike] = None,
        boundary_layer: Optional[ArrayLike] = None,
        k: Optional[ArrayLike] = None,
        params: Optional[Dict[str, Any]] = None,
        dt: float = 0.01,
        model: Optional[Arm2] = None,
    ) -> SmcController: ...
    def step(
        self, theta: ArrayLike, dtheta: ArrayLike, theta_ref: ArrayLike, dtheta_ref: ArrayLike, ddtheta_ref: ArrayLike
    ) -> _StepResult: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...

@final
class FsmcController:
    def __new__(
        cls,
        *,
        breakpoints: Optional[ArrayLike] = None,
        bandwidths: Optional[ArrayLike] = None,
        boundary_layer: Optional[ArrayLike] = None,
        k: Optional[ArrayLike] = None,
        params: Optional[Dict[str, Any]] = None,
        dt: float = 0.01,
        model: Optional[Arm2] = None,
    ) -> FsmcController: ...
    def step(
        self, theta: ArrayLike, dtheta: ArrayLike, theta_ref: ArrayLike, dtheta_ref: ArrayLike, ddtheta_ref: ArrayLike
    ) -> _StepResult: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...

@final
class IsmcController:
    def __new__(
        cls,
        *,
        lambda1: Optional[ArrayLike] = None,
        lambda2: Optional[ArrayLike] = None,
        filter_time_constant: Optional[ArrayLike] = None,
        k: Optional[ArrayLike] = None,
        anti_windup: Optional[str] = None,
        params: Optional[Dict[str, Any]] = None,
        dt: float = 0.01,
        model: Optional[Arm2] = None,
    ) -> IsmcController: ...
    def step(
        self, theta: ArrayLike, dtheta: ArrayLike, theta_ref: ArrayLike, dtheta_ref: ArrayLike, ddtheta_ref: ArrayLike
    ) -> _StepResult: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...

@final
class StaController:
    def __new__(
        cls,
        *,
        lambda_: Optional[ArrayLike] = None,
        k1: Optional[ArrayLike] = None,
        k2: Optional[ArrayLike] = None,
        beta: Optional[ArrayLike] = None,
        integral_bound: Optional[ArrayLike] = None,
        anti_windup: Optional[str] = None,
        allocation: Optional[str] = None,
        params: Optional[Dict[str, Any]] = None,
        dt: float = 0.01,
        model: Optional[Arm2] = None,
    ) -> StaController: ...
    def step(
        self, theta: ArrayLike, dtheta: ArrayLike, theta_ref: ArrayLike, dtheta_ref: ArrayLike, ddtheta_ref: ArrayLike
    ) -> _StepResult: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...

@final
class Smc1Controller:
    def __new__(
        cls,
        *,
        lambda_: Optional[float] = None,
        eta: Optional[float] = None,
        boundary_layer: Optional[float] = None,
        f_uncertainty: Optional[float] = None,
        b_low: Optional[float] = None,
        b_high: Optional[float] = None,
        beta: Optional[float] = None,
        b_floor: Optional[float] = None,
        params: Optional[Dict[str, Any]] = None,
        dt: float = 0.01,
        model: Optional[OneJointLimb] = None,
    ) -> Smc1Controller: ...
    @property
    def beta(self) -> float: ...
    def step(
        self, theta: ArrayLike, dtheta: ArrayLike, theta_ref: ArrayLike, dtheta_ref: ArrayLike, ddtheta_ref: ArrayLike
    ) -> _StepResult: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...

@final
class PidController:
    def __new__(
        cls,
        *,
        kp: Optional[ArrayLike] = None,
        ki: Optional[ArrayLike] = None,
        kd: Optional[ArrayLike] = None,
        derivative_filter: Optional[ArrayLike] = None,
        output_min: Optional[ArrayLike] = None,
        output_max: Optional[ArrayLike] = None,
        direction: Optional[ArrayLike] = None,
        omega: float = 8.0,
        theta0: Optional[ArrayLike] = None,
        params: Optional[Dict[str, Any]] = None,
        dt: float = 0.01,
        model: Optional[Arm2] = None,
    ) -> PidController: ...
    def step(
        self, theta: ArrayLike, dtheta: ArrayLike, theta_ref: ArrayLike, dtheta_ref: ArrayLike, ddtheta_ref: ArrayLike
    ) -> _StepResult: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...

@final
class StateFeedbackController:
    def __new__(
        cls,
        *,
        k_position: Optional[float] = None,
        c: Optional[float] = None,
        pressure_min: Optional[float] = None,
        pressure_max: Optional[float] = None,
        params: Optional[Dict[str, Any]] = None,
        dt: float = 0.01,
    ) -> StateFeedbackController: ...
    def step(
        self, theta: ArrayLike, dtheta: ArrayLike, theta_ref: ArrayLike, dtheta_ref: ArrayLike, ddtheta_ref: ArrayLike
    ) -> _StepResult: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...

@final
class StateFeedback2Controller:
    def __new__(
        cls,
        *,
        gain: Optional[ArrayLike] = None,
        feed_forward: Union[str, ArrayLike, None] = None,
        omega: Optional[float] = None,
        theta0: Optional[ArrayLike] = None,
        params: Optional[Dict[str, Any]] = None,
        dt: float = 0.01,
        model: Optional[Arm2] = None,
    ) -> StateFeedback2Controller: ...
    @property
    def gain(self) -> _F64: ...
    def step(
        self, theta: ArrayLike, dtheta: ArrayLike, theta_ref: ArrayLike, dtheta_ref: ArrayLike, ddtheta_ref: ArrayLike
    ) -> _StepResult: ...
    def reset(self) -> None: ...
    @property
    def period(self) -> float: ...
