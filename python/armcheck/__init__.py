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
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

try:
    from . import _armcheck  # noqa: F401
except ImportError as _missing:
    # A package built with MuJoCo (the cargo feature `mujoco`) loads
    # libmujoco.so.X.Y.Z from the `mujoco` wheel installed beside it; the
    # loader's own message names the file it did not find.
    if "libmujoco" not in str(_missing):
        raise
    raise ImportError(
        f"{_missing}: this armcheck was built with MuJoCo and loads its library from the "
        "`mujoco` package beside it in site-packages; install the release it was built "
        "against (pip install 'mujoco==X.Y.Z', the version in the file name above, or "
        "pip install 'armcheck[mujoco]'), or rebuild armcheck without the feature `mujoco`"
    ) from _missing

from ._armcheck import (
    Model,
    _audit,
    _crosscheck,
    _derive,
    _diff,
    _follow,
    _identify,
    _lint,
    _log_check,
    _reproduce,
    _simulate,
    _survey_corpus,
    _survey_one,
    _survey_options,
    _survey_timed_out,
    _view,
    get_num_threads,
    load,
    loads,
    model_names,
    set_num_threads,
)
from ._errors import (
    ArmcheckError,
    CheckError,
    ControlError,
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


_Path = Union[str, "os.PathLike[str]"]


def crosscheck(
    model: Model,
    *,
    states: int = 200,
    seed: int = 7,
    tol: float = 1e-9,
    reference: str = "recursive",
    html: Optional[_Path] = None,
) -> Result:
    """Every model armcheck has against ``reference`` at ``states`` random
    states, term by term, and the closed-loop trajectories, as ``armcheck
    crosscheck --json`` reports them (``result.terms``, ``result.trajectory``).
    ``html``: also write ``--html``'s page there (the CLI's page for the
    same input; the model loaded from a file)."""
    return Result("crosscheck", json.loads(_crosscheck(model, states, seed, tol, reference, html)))



def lint(
    path: _Path,
    *,
    package_path: Union[_Path, Sequence[_Path], None] = None,
    tip: Optional[str] = None,
    density: Tuple[float, float] = (100.0, 25_000.0),
    html: Optional[_Path] = None,
) -> Result:
    """The linter's findings on the URDF file ``path`` (inertias against the
    geometry, units, joint conventions), as ``armcheck lint --json`` reports
    them (``result.findings``, ``result.summary``). ``package_path``: the
    folders where ``package://`` meshes are found (then ``ROS_PACKAGE_PATH``'s).
    ``html``: also write ``--html``'s page there (the CLI's page)."""
    return Result("lint", json.loads(_lint(path, _paths(package_path), tip, density, html)))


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


_Pairs = Union[Mapping[str, str], Sequence[Tuple[str, str]], None]


def _pairs(pairs: _Pairs) -> List[Tuple[str, str]]:
    """``{"a": "b"}`` or ``[("a", "b")]`` as a list of pairs."""
    if pairs is None:
        return []
    if isinstance(pairs, Mapping):
        return list(pairs.items())
    return [(a, b) for a, b in pairs]


def diff(
    a: _Path,
    b: Optional[_Path] = None,
    *,
    engine: Optional[str] = None,
    tip: Optional[str] = None,
    map: _Pairs = None,
    states: int = 20,
    tol: float = 1e-6,
    seed: int = 14,
    html: Optional[_Path] = None,
) -> Result:
    """Two readings of one robot, body by body, as ``armcheck diff A B
    --json`` reports them: ``result.agree``, ``result.first_divergence``
    (the first body where they part, the quantity and its likely cause,
    each cause tested by applying it to A), ``result.terms`` (M, G, b at
    ``states`` random states). ``a`` is a URDF file, ``b`` a second URDF;
    ``map``: names in A and their names in B (``{"shoulder": "joint1"}``,
    or a rule ``{"panda_*": "fr3_*"}``). Without ``b``, ``engine="mujoco"``
    compares A with MuJoCo's own reading of it, and ``b`` may be an MJCF
    file, in a package built with MuJoCo (docs/guide/python.md);
    ``rapier3d-urdf`` is a cargo feature of the CLI only. ``html``: also
    write ``--html``'s page there (the CLI's page)."""
    document = _diff(a, b, engine, tip, _pairs(map), states, tol, seed, html)
    return Result("diff", json.loads(document))


class _LogRead(TypedDict):
    columns: List[Tuple[str, str]]
    degrees: bool
    cutoff: float
    max_gap: float


def _log_read(columns: _Pairs, degrees: bool, cutoff: float, max_gap: float) -> _LogRead:
    return {"columns": _pairs(columns), "degrees": degrees, "cutoff": cutoff, "max_gap": max_gap}


def log_check(
    model: Model,
    log: _Path,
    *,
    models: str = "all",
    columns: _Pairs = None,
    degrees: bool = False,
    cutoff: float = 10.0,
    max_gap: float = 0.02,
    html: Optional[_Path] = None,
) -> Result:
    """How far the dynamics models of the arm are from a measured torque log
    (a CSV with t, q1…, optionally qd1…, tau1…, or the URDF's joint names),
    as ``armcheck log-check --json`` reports it: ``result.models[name]``
    per joint the residual, the friction fit and the verdict. ``models``: a
    model name or ``all``; ``columns``: other column names (``{"t":
    "time"}``); ``cutoff`` (Hz) and ``max_gap`` (s) as ``--cutoff`` and
    ``--max-gap``. Besides the document, ``result.t``, ``result.tau``
    (measured, samples × nq) and ``result.predicted[name]`` (each model
    that ran) are numpy arrays. ``html``: also write ``--html``'s page
    there (the CLI's page; the model loaded from a file)."""
    document, t, tau, predicted = _log_check(
        model, log, **_log_read(columns, degrees, cutoff, max_gap), models=models, html=html
    )
    n = model.nq
    arrays: Dict[str, Any] = {
        "t": np.array(t),
        "tau": np.array(tau).reshape(-1, n),
        "predicted": {name: np.array(p).reshape(-1, n) for name, p in predicted},
    }
    return Result("log-check", json.loads(document), arrays=arrays)


def identify(
    model: Model,
    log: _Path,
    *,
    friction: bool = True,
    friction_width: float = 0.02,
    prior: float = 1.0,
    validate_from: float = 0.6,
    write_urdf: Optional[_Path] = None,
    columns: _Pairs = None,
    degrees: bool = False,
    cutoff: float = 10.0,
    max_gap: float = 0.02,
    html: Optional[_Path] = None,
) -> Result:
    """The inertial parameters and joint friction a measured torque log
    supports, as ``armcheck identify --json`` reports them:
    ``result.base_parameters``, ``result.friction``, the physically
    consistent fit (``result.links``), the validation on the log from
    ``validate_from`` on. ``write_urdf``: write the URDF with the
    consistent fit there (``result.urdf_written``, ``result.urdf_notes``).
    The log is read as by :func:`log_check`. ``html``: also write
    ``--html``'s page there (the CLI's page; the model loaded from a file)."""
    document, text = _identify(
        model,
        log,
        **_log_read(columns, degrees, cutoff, max_gap),
        friction=friction,
        friction_width=friction_width,
        prior=prior,
        validate_from=validate_from,
        fitted=write_urdf is not None,
        html=html,
    )
    found = json.loads(document)
    if write_urdf is not None and text is not None:
        with open(write_urdf, "w", encoding="utf-8") as out:
            out.write(text)
        found["urdf_written"] = os.fspath(write_urdf)
    return Result("identify", found)


def reproduce(
    model: Optional[Model] = None,
    *,
    out: _Path = "out/reproduce",
    dt: float = 1e-4,
    duration: float = 3.0,
    saturation: bool = False,
    every: int = 1,
    html: Optional[_Path] = None,
) -> Result:
    """The paper's whole experiment, as ``armcheck reproduce --json``
    reports it: its printed equations audited on the arm, LQR against the
    printed K, LQR and PID on the analytic and Rapier plants, with the
    report (``report.md``), the runs' CSVs (every ``every``-th sample) and
    the figures written into ``out`` (``result.files``). ``model``: an arm
    of the paper's form (three revolute joints with Table II's structure;
    ``None``: the shipped arm). ``html``: also write ``--html``'s page
    there (the CLI's page). Runs with the GIL released."""
    return Result(
        "reproduce", json.loads(_reproduce(model, out, dt, duration, saturation, every, html))
    )


def _vector(name: str, values: ArrayLike) -> List[float]:
    """A joint vector given as any float64 array-like, as a list; refused
    unless one-dimensional."""
    a = np.asarray(values, dtype=np.float64)
    if a.ndim != 1:
        raise SizeError(f"{name} must be a vector, not an array of shape {a.shape}")
    listed: List[float] = a.tolist()
    return listed


def _joints(name: str, values: Optional[ArrayLike]) -> Optional[List[float]]:
    """:func:`_vector`, ``None`` staying ``None``."""
    return None if values is None else _vector(name, values)


def simulate(
    model: Model,
    start: Optional[ArrayLike] = None,
    goal: Optional[ArrayLike] = None,
    *,
    from_xyz: Optional[ArrayLike] = None,
    to_xyz: Optional[ArrayLike] = None,
    branch: str = "elbow-down",
    controller: str = "both",
    plant: str = "both",
    dt: float = 1e-4,
    duration: float = 3.0,
    kp: Optional[ArrayLike] = None,
    ki: Optional[ArrayLike] = None,
    kd: Optional[ArrayLike] = None,
    pid_omega: Optional[float] = None,
    pid_zeta: Optional[float] = None,
    pid_rule: Optional[str] = None,
    q_diag: Optional[ArrayLike] = None,
    r_diag: Optional[ArrayLike] = None,
    saturation: bool = False,
    out: Optional[_Path] = None,
    every: Optional[int] = None,
    every_sample: bool = False,
    html: Optional[_Path] = None,
) -> Result:
    """A closed-loop point-to-point move from rest at ``start`` to ``goal``
    (joint positions, or tool positions ``from_xyz``, ``to_xyz`` in metres
    solved by IK, ``branch`` the elbow's on the paper's arm), as
    ``armcheck simulate --json`` reports it:
    ``result.metrics[plant][controller]`` (settling, overshoot, peak
    torque, effort, cost J per joint), ``result.gains``, ``result.step``
    (the time step chosen), ``result.limit_violations``; ``str(result)`` is
    the command's text. The keywords are the command's options:
    ``controller`` (``lqr``, ``pid`` or ``both``), ``plant`` (``analytic``,
    ``rapier`` or ``both``, or ``mujoco`` in a package built with MuJoCo:
    its Euler integrator, as the CLI's default), ``dt``, ``duration``, the PID's gains ``kp``,
    ``ki``, ``kd`` (all three or none) or its tuning rule ``pid_omega``,
    ``pid_zeta``, ``pid_rule`` (``computed-torque``, the default, ``decoupled`` or ``per-joint``), the LQR
    weights ``q_diag`` (2·nq values) and ``r_diag`` (nq), ``saturation``,
    and ``out`` (a folder for the runs' CSVs, every ``every``-th sample,
    and figures). The linearisation and the analytic plant use the model's
    dynamics model (``m.model("lagrange-euler")`` is ``--model
    lagrange-euler``). ``result.trajectories[plant][controller]`` holds
    each run's samples as numpy arrays ``t``, ``q``, ``qd``, ``tau``
    (samples × nq): the command's figure decimation (every peak and trough
    of q and τ, the first and the last sample) unless ``every_sample``
    (then every step, up to 10⁶ of them). ``html``: also write
    ``--html``'s page there (the CLI's page; the model loaded from a
    file). Runs with the GIL released."""
    document, text, runs = _simulate(
        model,
        _joints("start", start),
        _joints("goal", goal),
        _joints("from_xyz", from_xyz),
        _joints("to_xyz", to_xyz),
        branch,
        controller,
        plant,
        dt,
        duration,
        _joints("kp", kp),
        _joints("ki", ki),
        _joints("kd", kd),
        pid_omega,
        pid_zeta,
        pid_rule,
        _joints("q_diag", q_diag),
        _joints("r_diag", r_diag),
        saturation,
        out,
        every,
        every_sample,
        html,
    )
    trajectories: Dict[str, Dict[str, Dict[str, NDArray[np.float64]]]] = {}
    for plant_name, controller_name, t, q, qd, tau in runs:
        trajectories.setdefault(plant_name, {})[controller_name] = _samples(model.nq, t, q, qd, tau)
    return Result("simulate", json.loads(document), text, {"trajectories": trajectories})


def _samples(
    n: int, t: List[float], q: List[float], qd: List[float], tau: List[float]
) -> Dict[str, NDArray[np.float64]]:
    """A run's kept samples as arrays: ``t`` (samples), ``q``, ``qd``,
    ``tau`` (samples × n) from the row-major lists the module returns."""
    return {
        "t": np.array(t),
        "q": np.array(q).reshape(-1, n),
        "qd": np.array(qd).reshape(-1, n),
        "tau": np.array(tau).reshape(-1, n),
    }


def follow(
    model: Model,
    reference: _Path,
    *,
    plant: str = "both",
    dt: float = 1e-4,
    duration: Optional[float] = None,
    pid_omega: Optional[float] = None,
    pid_zeta: Optional[float] = None,
    saturation: bool = False,
    out: Optional[_Path] = None,
    every: Optional[int] = None,
) -> Result:
    """The arm tracking the reference trajectory in the CSV ``reference``
    (t, q1…, qd1…, qdd1…, as ``armcheck excite`` writes it) by computed
    torque on each plant, as ``armcheck simulate URDF --follow REFERENCE
    --json`` reports it: ``result.tracking[plant]`` (per joint the RMS and
    largest error e = q_r − q and when it peaked, ``worst_rms``,
    ``worst_max``), ``result.controller`` (the law, ω, ζ), ``result.follow``
    (the reference). The keywords are the command's options: ``plant``
    (``analytic``, ``rapier``, ``both``, or ``mujoco`` in a package built
    with MuJoCo), ``dt``, ``duration`` (at most, and by default, the
    reference's span), ``pid_omega``, ``pid_zeta``, ``saturation``, ``out``
    (a folder for ``run_PLANT_follow.csv``: t, q, qd, tau, what
    ``log_check`` and ``identify`` read) and ``every`` (the sample stride).
    ``result.trajectories[plant]`` holds each run's kept samples as numpy
    arrays ``t``, ``q``, ``qd``, ``tau``. The inverse dynamics of the law
    are the model's (``m.model("lagrange-euler")`` is ``--model
    lagrange-euler``). Runs with the GIL released."""
    document, text, runs = _follow(
        model, reference, plant, dt, duration, pid_omega, pid_zeta, saturation, out, every
    )
    trajectories = {plant_name: _samples(model.nq, t, q, qd, tau) for plant_name, _law, t, q, qd, tau in runs}
    return Result("simulate", json.loads(document), text, {"trajectories": trajectories})


def view(
    model: Model,
    out: _Path,
    *,
    q: Optional[ArrayLike] = None,
    package_path: Union[_Path, Sequence[_Path], None] = None,
) -> None:
    """``armcheck view``: one self-contained HTML page of the arm (loaded
    from a file) at ``q`` (default zeros), written to ``out``, the page the
    CLI writes for the same file and load options. ``package_path`` as
    :func:`lint`'s."""
    _view(model, out, None if q is None else _vector("q", q), _paths(package_path))


def _paths(package_path: Union[_Path, Sequence[_Path], None]) -> List[_Path]:
    if package_path is None:
        return []
    if isinstance(package_path, (str, os.PathLike)):
        return [package_path]
    return list(package_path)


def survey_corpus(paths: Sequence[_Path]) -> List[Dict[str, Any]]:
    """The descriptions (``.urdf`` files) under ``paths`` in the order of
    ``armcheck survey`` (each path's files sorted by their path relative to
    it): dicts with ``path``, ``file``, ``index`` and ``total``."""
    found: List[Dict[str, Any]] = json.loads(_survey_corpus(list(paths)))
    return found


def survey_options(
    *,
    package_path: Union[_Path, Sequence[_Path], None] = None,
    budget: Optional[float] = None,
    memory_mib: Optional[int] = None,
) -> Dict[str, Any]:
    """The options every row of a survey records (``armcheck survey``'s
    ``--package-path``, ``--budget``, ``--memory``; ``None``: its defaults)."""
    options: Dict[str, Any] = json.loads(_survey_options(_paths(package_path), budget, memory_mib))
    return options


def survey_one(description: Dict[str, Any], options: Dict[str, Any]) -> Dict[str, Any]:
    """One description's row, as ``armcheck survey`` writes it (load, lint,
    crosscheck, base parameters), computed in this process with the GIL
    released: the budget and memory cap are the caller's to enforce (a Ray
    task is cancelled, see ``examples/ray_survey.py``); a panic is the row's
    failure."""
    row: Dict[str, Any] = json.loads(_survey_one(json.dumps(description), json.dumps(options)))
    return row


def survey_timed_out(
    description: Dict[str, Any], options: Dict[str, Any], seconds: float
) -> Dict[str, Any]:
    """The row ``armcheck survey`` writes for a description whose budget ran out."""
    row: Dict[str, Any] = json.loads(
        _survey_timed_out(json.dumps(description), json.dumps(options), seconds)
    )
    return row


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
    "ControlError",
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
    "diff",
    "follow",
    "fk",
    "get_num_threads",
    "gravity",
    "identify",
    "jacobian",
    "lint",
    "load",
    "loads",
    "log_check",
    "minverse",
    "model_names",
    "nonlinear_effects",
    "reproduce",
    "rnea",
    "rnea_derivatives",
    "set_num_threads",
    "simulate",
    "survey_corpus",
    "survey_one",
    "survey_options",
    "survey_timed_out",
    "view",
]
