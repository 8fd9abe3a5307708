"""Stubs of the compiled module ``armcheck._armcheck``."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing import final

__all__ = [
    "Model",
    "load",
    "loads",
    "model_names",
    "set_num_threads",
    "get_num_threads",
    "_audit",
    "_crosscheck",
    "_derive",
    "_lint",
    "_diff",
    "_log_check",
    "_identify",
    "_reproduce",
    "_simulate",
    "_follow",
    "_view",
    "_raise_panic",
    "_survey_options",
    "_survey_corpus",
    "_survey_one",
    "_survey_timed_out",
]

_Lock = Union[Mapping[str, float], Sequence[Tuple[str, float]]]

@final
class Model:
    """A robot arm read from URDF and one dynamics model of it."""

    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def tip(self) -> str: ...
    @property
    def model_name(self) -> str: ...
    def info(self) -> Dict[str, Any]: ...
    def model(self, name: str) -> Model: ...
    def rnea(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> NDArray[np.float64]: ...
    def crba(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def aba(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> NDArray[np.float64]: ...
    def gravity(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def nonlinear_effects(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]: ...
    def coriolis_matrix(self, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]: ...
    def rnea_derivatives(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> NDArray[np.float64]: ...
    def aba_derivatives(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> NDArray[np.float64]: ...
    def minverse(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def fk(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def jacobian(self, q: ArrayLike) -> NDArray[np.float64]: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

def load(
    path: Union[str, os.PathLike[str]],
    tip: Optional[str] = None,
    lock: Optional[_Lock] = None,
    gravity: Optional[ArrayLike] = None,
    allow_missing_inertial: bool = False,
) -> Model: ...
def loads(
    text: str,
    tip: Optional[str] = None,
    lock: Optional[_Lock] = None,
    gravity: Optional[ArrayLike] = None,
    allow_missing_inertial: bool = False,
    source: str = "<string>",
) -> Model: ...
def model_names() -> List[str]: ...
def set_num_threads(n: Optional[int] = None) -> None: ...
def get_num_threads() -> int: ...
def _audit(
    model: Model,
    equations: Union[str, os.PathLike[str], None],
    tol: float,
    states: int,
    families: int,
    family_states: int,
    seed: int,
    reference: str,
) -> str: ...
def _crosscheck(
    model: Model, states: int, seed: int, tol: float, reference: str, html: Union[str, os.PathLike[str], None]
) -> str: ...
def _derive(
    model: Model, terms: str, symbols: str, states: int, seed: int, format: Optional[str]
) -> Tuple[str, str]: ...
def _lint(
    path: Union[str, os.PathLike[str]],
    package_paths: Sequence[Union[str, os.PathLike[str]]],
    tip: Optional[str],
    density: Tuple[float, float],
    html: Union[str, os.PathLike[str], None],
) -> str: ...
def _diff(
    a: Union[str, os.PathLike[str]],
    b: Union[str, os.PathLike[str], None],
    engine: Optional[str],
    tip: Optional[str],
    map: Sequence[Tuple[str, str]],
    states: int,
    tol: float,
    seed: int,
    html: Union[str, os.PathLike[str], None],
) -> str: ...
def _log_check(
    model: Model,
    log: Union[str, os.PathLike[str]],
    columns: Sequence[Tuple[str, str]],
    degrees: bool,
    cutoff: float,
    max_gap: float,
    models: str,
    html: Union[str, os.PathLike[str], None],
) -> Tuple[str, List[float], List[float], List[Tuple[str, List[float]]]]: ...
def _identify(
    model: Model,
    log: Union[str, os.PathLike[str]],
    columns: Sequence[Tuple[str, str]],
    degrees: bool,
    cutoff: float,
    max_gap: float,
    friction: bool,
    friction_width: float,
    prior: float,
    validate_from: float,
    fitted: bool,
    html: Union[str, os.PathLike[str], None],
) -> Tuple[str, Optional[str]]: ...
def _reproduce(
    model: Optional[Model],
    out: Union[str, os.PathLike[str]],
    dt: float,
    duration: float,
    saturation: bool,
    every: int,
    html: Union[str, os.PathLike[str], None],
) -> str: ...
def _simulate(
    model: Model,
    start: Optional[List[float]],
    goal: Optional[List[float]],
    from_xyz: Optional[List[float]],
    to_xyz: Optional[List[float]],
    branch: str,
    controller: str,
    plant: str,
    dt: float,
    duration: float,
    kp: Optional[List[float]],
    ki: Optional[List[float]],
    kd: Optional[List[float]],
    pid_omega: Optional[float],
    pid_zeta: Optional[float],
    pid_rule: Optional[str],
    q_diag: Optional[List[float]],
    r_diag: Optional[List[float]],
    saturation: bool,
    out: Union[str, os.PathLike[str], None],
    every: Optional[int],
    every_sample: bool,
    html: Union[str, os.PathLike[str], None],
) -> Tuple[str, str, List[Tuple[str, str, List[float], List[float], List[float], List[float]]]]: ...
def _follow(
    model: Model,
    reference: Union[str, os.PathLike[str]],
    plant: str,
    dt: float,
    duration: Optional[float],
    pid_omega: Optional[float],
    pid_zeta: Optional[float],
    saturation: bool,
    out: Union[str, os.PathLike[str], None],
    every: Optional[int],
) -> Tuple[str, str, List[Tuple[str, str, List[float], List[float], List[float], List[float]]]]: ...
def _view(
    model: Model,
    out: Union[str, os.PathLike[str]],
    q: Optional[List[float]],
    package_paths: Sequence[Union[str, os.PathLike[str]]],
) -> None: ...
def _raise_panic() -> None: ...
def _survey_options(
    package_paths: Sequence[Union[str, os.PathLike[str]]],
    budget: Optional[float],
    memory_mib: Optional[int],
) -> str: ...
def _survey_corpus(paths: Sequence[Union[str, os.PathLike[str]]]) -> str: ...
def _survey_one(description: str, options: str) -> str: ...
def _survey_timed_out(description: str, options: str, seconds: float) -> str: ...
