"""armcheck: the dynamics of a robot arm described in URDF, in Pinocchio's words.

>>> import armcheck
>>> m = armcheck.load("urdf/ur5.urdf")            # doctest: +SKIP
>>> M = armcheck.crba(m, [0.1, -0.4, 0.9, 0.0, 0.3, 0.2])  # doctest: +SKIP

Every kernel is a free function with Pinocchio's name and argument order
(the model first, no ``data``) and a method of :class:`Model`. It takes one
state (vectors of ``nq`` values: any float64 array-like) or a batch
(``N × nq`` arrays, one row per state), computed on every core with the GIL
released; a batch's rows are bit-identical to single calls.
"""

from __future__ import annotations

import json
import os
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._armcheck import (
    Model,
    _audit,
    _crosscheck,
    _derive,
    _lint,
    get_num_threads,
    load,
    loads,
    model_names,
    set_num_threads,
)
from ._errors import (
    ArmcheckError,
    CheckError,
    DynamicsError,
    InternalError,
    ModelDoesNotFitError,
    NotFiniteError,
    SizeError,
    UnavailableError,
    UnknownModelError,
    UrdfError,
    UrdfReadError,
)
from ._result import Result


def rnea(model: Model, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> NDArray[np.float64]:
    """τ = M(q) a + C(q, v) v + G(q) (Pinocchio's ``rnea``)."""
    return model.rnea(q, v, a)


def crba(model: Model, q: ArrayLike) -> NDArray[np.float64]:
    """The full symmetric mass matrix M(q) (Pinocchio's ``crba``, both triangles)."""
    return model.crba(q)


def aba(model: Model, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> NDArray[np.float64]:
    """q̈ = M(q)⁻¹ (τ − C(q, v) v − G(q)) (Pinocchio's ``aba``)."""
    return model.aba(q, v, tau)


def rnea_derivatives(
    model: Model, q: ArrayLike, v: ArrayLike, a: ArrayLike
) -> Tuple[NDArray[np.float64], NDArray[np.float64]]:
    """∂τ/∂q and ∂τ/∂v of ``rnea(model, q, v, a)`` (Pinocchio's
    ``computeRNEADerivatives``; ∂τ/∂a is ``crba``). For a batch of states,
    each has the batch as its first axis."""
    d = model.rnea_derivatives(q, v, a)
    return d[..., 0, :, :], d[..., 1, :, :]


def aba_derivatives(
    model: Model, q: ArrayLike, v: ArrayLike, tau: ArrayLike
) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """∂q̈/∂q, ∂q̈/∂v and ∂q̈/∂τ = M⁻¹ of ``aba(model, q, v, tau)``
    (Pinocchio's ``computeABADerivatives``). For a batch of states, each has
    the batch as its first axis."""
    d = model.aba_derivatives(q, v, tau)
    return d[..., 0, :, :], d[..., 1, :, :], d[..., 2, :, :]


def minverse(model: Model, q: ArrayLike) -> NDArray[np.float64]:
    """M(q)⁻¹, both triangles (Pinocchio's ``computeMinverse`` fills the upper one)."""
    return model.minverse(q)


def gravity(model: Model, q: ArrayLike) -> NDArray[np.float64]:
    """G(q) (Pinocchio's ``computeGeneralizedGravity``)."""
    return model.gravity(q)


def nonlinear_effects(model: Model, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
    """C(q, v) v + G(q) (Pinocchio's ``nonLinearEffects``)."""
    return model.nonlinear_effects(q, v)


def coriolis_matrix(model: Model, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
    """C(q, v) with C(q, v) v the bias (Pinocchio's ``computeCoriolisMatrix``)."""
    return model.coriolis_matrix(q, v)


def fk(model: Model, q: ArrayLike) -> NDArray[np.float64]:
    """The tool frame's 4 × 4 pose in the root frame."""
    return model.fk(q)


def jacobian(model: Model, q: ArrayLike) -> NDArray[np.float64]:
    """The tool frame's 6 × nq geometric Jacobian, ``[linear; angular]`` in world axes."""
    return model.jacobian(q)


def audit(
    model: Model,
    equations: Union[str, "os.PathLike[str]", None] = None,
    *,
    tol: float = 1e-6,
    states: int = 1000,
    families: int = 12,
    family_states: int = 100,
    seed: int = 2024,
    reference: str = "recursive",
) -> Result:
    """Judges each equation of ``equations`` (a TOML file, as ``armcheck audit
    --equations``; ``None``: the paper's printed equations, which fit the
    paper's arm) on the model's arm: ``result.items[k]["verdict"]`` is
    ``holds``, ``holds-if`` or ``wrong``, as ``armcheck audit --json`` says.
    Runs on every core with the GIL released."""
    document = _audit(model, equations, tol, states, families, family_states, seed, reference)
    return Result("audit", json.loads(document))


def crosscheck(
    model: Model,
    *,
    states: int = 200,
    seed: int = 7,
    tol: float = 1e-9,
    reference: str = "recursive",
) -> Result:
    """Every model armcheck has against ``reference`` at ``states`` random
    states, term by term, and the closed-loop trajectories, as ``armcheck
    crosscheck --json`` reports them (``result.terms``, ``result.trajectory``)."""
    return Result("crosscheck", json.loads(_crosscheck(model, states, seed, tol, reference)))


_Path = Union[str, "os.PathLike[str]"]


def lint(
    path: _Path,
    *,
    package_path: Union[_Path, Sequence[_Path], None] = None,
    tip: Optional[str] = None,
    density: Tuple[float, float] = (100.0, 25_000.0),
) -> Result:
    """The linter's findings on the URDF file ``path`` (inertias against the
    geometry, units, joint conventions), as ``armcheck lint --json`` reports
    them (``result.findings``, ``result.summary``). ``package_path``: the
    folders where ``package://`` meshes are found (then ``ROS_PACKAGE_PATH``'s)."""
    if package_path is None:
        paths: List[_Path] = []
    elif isinstance(package_path, (str, os.PathLike)):
        paths = [package_path]
    else:
        paths = list(package_path)
    return Result("lint", json.loads(_lint(path, paths, tip, density)))


def derive(
    model: Model,
    *,
    terms: str = "M,C,G,b",
    symbols: str = "all",
    states: int = 100,
    seed: int = 15,
    format: Optional[str] = None,
) -> Result:
    """The exact closed forms of ``terms`` (a list of M, C, G, b, fk,
    regressor) with ``symbols`` (all, none, or a list of mass, com, inertia,
    length, gravity) as symbols, as ``armcheck derive --json`` reports them
    (``result.terms[k]["expr"]``); ``str(result)`` is what ``armcheck derive
    [--format toml|latex|markdown]`` prints (``toml`` is an equations file
    :func:`audit` reads). ``states``, ``seed``: with ``regressor``, the
    random states over which Y is stacked for the base parameters' rank."""
    document, text = _derive(model, terms, symbols, states, seed, format)
    return Result("derive", json.loads(document), text)


def _unpickle(
    text: str,
    source: str,
    tip: Optional[str],
    lock: Sequence[Tuple[str, float]],
    gravity: Sequence[float],
    allow_missing_inertial: bool,
    model_name: str,
) -> Model:
    """A pickled :class:`Model` back (``Model.__reduce__`` names this function)."""
    arm = loads(
        text,
        tip=tip,
        lock=list(lock),
        gravity=list(gravity),
        allow_missing_inertial=allow_missing_inertial,
        source=source,
    )
    return arm.model(model_name)


# Every public name (the exceptions as in _errors.__all__, which mypy does
# not follow through `+=`).
__all__ = [
    "ArmcheckError",
    "CheckError",
    "DynamicsError",
    "InternalError",
    "Model",
    "ModelDoesNotFitError",
    "NotFiniteError",
    "Result",
    "SizeError",
    "UnavailableError",
    "UnknownModelError",
    "UrdfError",
    "UrdfReadError",
    "aba",
    "aba_derivatives",
    "audit",
    "coriolis_matrix",
    "crba",
    "crosscheck",
    "derive",
    "fk",
    "get_num_threads",
    "gravity",
    "jacobian",
    "lint",
    "load",
    "loads",
    "minverse",
    "model_names",
    "nonlinear_effects",
    "rnea",
    "rnea_derivatives",
    "set_num_threads",
]
