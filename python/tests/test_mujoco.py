"""``m.model("mujoco")``: MuJoCo's reading of the arm, in a package built
with MuJoCo (the cargo feature ``mujoco``, docs/guide/python.md); in a
package built without it, the error that says how to get it.

MuJoCo compiles the MJCF armcheck writes from the arm (one body per chain
body with its merged inertial, one joint per chain joint, numbers written
to round-trip) and computes in float64 with its own algorithms: M by
``mj_fullM`` of its composite rigid bodies, C v + G as ``qfrc_bias`` of its
RNE, q̈ from its own factorisation of M. What it adds to armcheck's rounding
is its compiler's: each body's inertia turned to principal axes (an
eigen-decomposition and a quaternion, each rounded to a few ε), the frames
composed in quaternions. Both sides are exact rigid-body algorithms on the
same numbers, so they differ by rounding only: a few ε times the chain's
length and the numbers' spread (TOL below, with what was measured). A
modelling difference (a wrong inertia, axis or frame) shows at 1e-4 and
more (``test_a_wrong_inertia_is_seen_through_mujoco``).
"""

from __future__ import annotations

import multiprocessing
import pickle
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Callable, Dict, List

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]
import pytest
from numpy.typing import NDArray

import armcheck

from conftest import URDF, Arm
from test_pinocchio import EPS, Peer, close, random_states

Vec = NDArray[np.float64]

MUJOCO = "mujoco" in armcheck.model_names()

with_mujoco = pytest.mark.skipif(
    not MUJOCO,
    reason="armcheck was built without MuJoCo (cargo feature `mujoco`; docs/guide/python.md)",
)
without_mujoco = pytest.mark.skipif(MUJOCO, reason="armcheck was built with MuJoCo")

# MuJoCo against Pinocchio and against armcheck's recursive model, relative
# to the result's scale (never below 1 absolute, as test_pinocchio's close).
# Measured with MuJoCo 4.2.0 at 100 random states of every shipped arm: at
# most 4.0e-14 (chain48's M against recursive), at most 3.7e-15 on the arms
# of 2 to 8 joints. The tolerance is test_pinocchio's RTOL for armcheck
# against Pinocchio: 25 times the largest measured, eight orders below a
# modelling error. q̈ is held to max(TOL, n ε κ(M)) as there.
TOL = 1e-12

# The derivatives of a model other than recursive are central differences of
# its own rnea/aba with step h = ∛ε·max(1, |x|) (armcheck's Dynamics
# defaults): truncation and rounding both about ε^(2/3) ≈ 4e-11 of τ's
# scale over h ≈ 6e-6, so about 1e-8 of the derivative's scale, times
# κ(M) for q̈'s (measured on the UR5: 1e-9 for ∂τ, up to 6e-8 for ∂q̈/∂v);
# 1e-6 is 16 times the largest measured and four orders below a wrong term.
TOL_DERIVATIVES = 1e-6


@with_mujoco
def test_mujoco_agrees_with_pinocchio_and_recursive(arm: Arm, rng: np.random.Generator) -> None:
    """On every shipped arm, MuJoCo's rnea, crba, gravity, nonlinear_effects
    and aba against Pinocchio's and against armcheck's default model."""
    default = armcheck.load(arm.path, tip=arm.tip)
    model = default.model("mujoco")
    assert model.model_name == "mujoco" and model.nq == default.nq
    peer = Peer(arm, model)
    pm, pd = peer.model, peer.data
    worst: Dict[str, float] = {}

    def check(name: str, ours: Vec, theirs: Vec, tol: float = TOL) -> None:
        worst[name] = max(worst.get(name, 0.0), close(ours, theirs) / tol)

    for q, v, a in random_states(model, rng):
        pq, pv, pa = peer.q(q), peer.v(v), peer.v(a)
        tau = model.rnea(q, v, a)
        check("rnea", tau, peer.vector(pin.rnea(pm, pd, pq, pv, pa)))
        check("rnea vs recursive", tau, default.rnea(q, v, a))
        mass = model.crba(q)
        check("crba", mass, peer.matrix(pin.crba(pm, pd, pq)))
        check("crba vs recursive", mass, default.crba(q))
        check("crba symmetric", mass, mass.T)
        g = model.gravity(q)
        check("gravity", g, peer.vector(pin.computeGeneralizedGravity(pm, pd, pq)))
        check("gravity vs recursive", g, default.gravity(q))
        nle = model.nonlinear_effects(q, v)
        check("nonlinear_effects", nle, peer.vector(pin.nonLinearEffects(pm, pd, pq, pv)))
        check("nonlinear_effects vs recursive", nle, default.nonlinear_effects(q, v))
        # q̈ carries κ(M) as in test_pinocchio: max(TOL, n ε κ) forward, and
        # the backward error rnea(aba(τ)) = τ at TOL.
        kappa = float(np.linalg.cond(mass))
        aba_tol = max(TOL, model.nq * EPS * kappa)
        qdd = model.aba(q, v, tau)
        check("rnea(aba) = tau", model.rnea(q, v, qdd), tau)
        check("aba vs recursive", qdd, default.aba(q, v, tau), aba_tol)
        if pm.nv == model.nv:
            check("aba", qdd, pin.aba(pm, pd, pq, pv, peer.v(tau)), aba_tol)
        # Kinematics are armcheck's own, whatever the dynamics model.
        assert np.array_equal(model.fk(q), default.fk(q))
        assert np.array_equal(model.jacobian(q), default.jacobian(q))
    print(f"{arm.id}: worst in units of {TOL:g}: " + ", ".join(f"{k} {w:.1e}" for k, w in worst.items()))
    bad = {k: w for k, w in worst.items() if not w <= 1.0}
    assert not bad, f"{arm.id}: worst differences in units of the tolerance {worst}"


@with_mujoco
def test_a_wrong_inertia_is_seen_through_mujoco(rng: np.random.Generator) -> None:
    """The comparison can fail: MuJoCo's reading of the UR5 with its
    forearm 1 % heavier is far from Pinocchio's reading of the true file."""
    text = (URDF / "ur5.urdf").read_text()
    heavier = text.replace('<mass value="2.275"/>', '<mass value="2.29775"/>', 1)
    assert heavier != text
    model = armcheck.loads(heavier).model("mujoco")
    peer = Peer(Arm(URDF / "ur5.urdf"), model)
    q = rng.uniform(-np.pi, np.pi, model.nq)
    assert close(model.crba(q), peer.matrix(pin.crba(peer.model, peer.data, peer.q(q)))) > 1e-4


@with_mujoco
def test_gravity_and_locks_reach_mujoco(rng: np.random.Generator) -> None:
    """The load options are MuJoCo's too: the Moon's gravity, along y, and
    the Panda's fingers locked open."""
    default = armcheck.load(
        URDF / "panda.urdf",
        tip="panda_hand",
        lock={"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.03},
        gravity=[0.0, 1.62, 0.0],
    )
    model = default.model("mujoco")
    for _ in range(10):
        q = rng.uniform(-2, 2, model.nq)
        assert close(model.gravity(q), default.gravity(q)) <= TOL
        assert close(model.crba(q), default.crba(q)) <= TOL
    plain = armcheck.load(URDF / "panda.urdf", tip="panda_hand").model("mujoco")
    assert close(plain.gravity(q), model.gravity(q)) > 1e-2


@with_mujoco
def test_mujoco_derivatives_are_pinocchios(rng: np.random.Generator) -> None:
    """∂τ/∂(q, v) and ∂q̈/∂(q, v, τ) of the mujoco model (central
    differences of MuJoCo's own rnea and aba) against Pinocchio's analytic
    derivatives on the UR5, and M⁻¹ (the inverse of MuJoCo's M)."""
    arm = Arm(URDF / "ur5.urdf")
    model = armcheck.load(arm.path).model("mujoco")
    peer = Peer(arm, model)
    pm, pd = peer.model, peer.data
    worst: Dict[str, float] = {}

    def check(name: str, ours: Vec, theirs: Vec) -> None:
        worst[name] = max(worst.get(name, 0.0), close(ours, theirs) / TOL_DERIVATIVES)

    for q, v, a in random_states(model, rng)[:10]:
        pq, pv, pa = peer.q(q), peer.v(v), peer.v(a)
        dq, dv = model.rnea_derivatives(q, v, a)
        theirs = pin.computeRNEADerivatives(pm, pd, pq, pv, pa)
        check("dtau_dq", dq, peer.matrix(theirs[0]))
        check("dtau_dv", dv, peer.matrix(theirs[1]))
        tau = model.rnea(q, v, a)
        ddq_dq, ddq_dv, minv = model.aba_derivatives(q, v, tau)
        theirs = pin.computeABADerivatives(pm, pd, pq, pv, peer.v(tau))
        check("ddq_dq", ddq_dq, theirs[0])
        check("ddq_dv", ddq_dv, theirs[1])
        check("ddq_dtau", minv, np.triu(theirs[2]) + np.triu(theirs[2], 1).T)
        check("minverse", model.minverse(q), minv)
    print("mujoco derivatives, worst in units of 1e-6:", worst)
    bad = {k: w for k, w in worst.items() if not w <= 1.0}
    assert not bad, f"worst differences in units of the tolerance {worst}"


@with_mujoco
def test_mujoco_gives_no_coriolis_matrix(ur5: armcheck.Model) -> None:
    """MuJoCo gives C(q, v) v (in qfrc_bias), not C itself."""
    with pytest.raises(armcheck.UnavailableError, match="mujoco"):
        ur5.model("mujoco").coriolis_matrix(np.zeros(6), np.ones(6))


KERNELS: Dict[str, Callable[[armcheck.Model, List[Vec]], Vec]] = {
    "rnea": lambda m, x: m.rnea(x[0], x[1], x[2]),
    "crba": lambda m, x: m.crba(x[0]),
    "aba": lambda m, x: m.aba(x[0], x[1], x[2]),
    "gravity": lambda m, x: m.gravity(x[0]),
    "nonlinear_effects": lambda m, x: m.nonlinear_effects(x[0], x[1]),
    "minverse": lambda m, x: m.minverse(x[0]),
}


@with_mujoco
@pytest.mark.parametrize("threads", [1, 2])
def test_a_mujoco_batch_is_the_loop_bit_for_bit(
    ur5: armcheck.Model, threads: int, rng: np.random.Generator
) -> None:
    """Each thread compiles its own MuJoCo model of the arm; the rows of a
    batch are the single calls' bits, on one thread or two."""
    model = ur5.model("mujoco")
    x = [rng.uniform(-2, 2, (200, model.nq)) for _ in range(3)]
    before = armcheck.get_num_threads()
    armcheck.set_num_threads(threads)
    try:
        for name, kernel in KERNELS.items():
            together = kernel(model, x)
            one_by_one = np.stack([kernel(model, [xi[k] for xi in x]) for k in range(200)])
            assert together.shape[0] == 200
            assert np.array_equal(together, one_by_one), name
    finally:
        armcheck.set_num_threads(before)


def _mujoco_in_child(model: armcheck.Model) -> bytes:
    result: bytes = model.crba(np.full(model.nq, 0.25)).tobytes()
    return result


@with_mujoco
def test_a_mujoco_model_pickles(rng: np.random.Generator) -> None:
    """It pickles as its URDF, options and model name, and comes back as the
    same MuJoCo model, here and in a fresh process (which loads libmujoco
    again)."""
    model = armcheck.load(URDF / "panda.urdf", tip="panda_hand", gravity=[0.0, 0.5, -9.8]).model(
        "mujoco"
    )
    back = pickle.loads(pickle.dumps(model))
    assert back.model_name == "mujoco" and repr(back) == repr(model)
    q, v, a = (rng.uniform(-1, 1, (20, model.nq)) for _ in range(3))
    assert np.array_equal(back.rnea(q, v, a), model.rnea(q, v, a))
    assert np.array_equal(back.crba(q), model.crba(q))
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.apply(_mujoco_in_child, (model,))
    assert there == model.crba(np.full(model.nq, 0.25)).tobytes()


@with_mujoco
def test_mujoco_errors_are_the_librarys(ur5: armcheck.Model) -> None:
    model = ur5.model("mujoco")
    with pytest.raises(armcheck.SizeError, match="^q has 5 values; the chain has 6 moving joints$"):
        model.rnea(np.zeros(5), np.zeros(6), np.zeros(6))
    with pytest.raises(armcheck.NotFiniteError):
        model.crba([0, 0, float("nan"), 0, 0, 0])
    with pytest.raises(armcheck.SizeError):
        model.gravity(np.zeros((3, 5)))


@with_mujoco
def test_the_library_loaded_is_the_mujoco_package_beside_armcheck() -> None:
    """The extension's run-time search path is site-packages/mujoco/ beside
    site-packages/armcheck/ (python/build.rs), not the folder it was built
    against: every libmujoco this process mapped is in that package."""
    maps = Path("/proc/self/maps")
    if not sys.platform.startswith("linux") or not maps.exists():
        pytest.skip("reads /proc/self/maps (Linux)")
    armcheck.load(URDF / "planar_2link.urdf").model("mujoco").crba([0.1, 0.2])
    mapped = {Path(line.split()[-1]) for line in maps.read_text().splitlines() if "libmujoco" in line}
    beside = (Path(armcheck.__file__).resolve().parent.parent / "mujoco").resolve()
    assert mapped, "no libmujoco mapped"
    assert all(p.resolve().parent == beside for p in mapped), (mapped, beside)


@with_mujoco
def test_without_the_mujoco_package_beside_it_the_import_says_what_to_install(
    tmp_path: Path,
) -> None:
    """A copy of the installed package in a folder with no mujoco/ beside
    it: the loader cannot find libmujoco, and the ImportError names the file
    and the pip install that fixes it (the loader's message kept)."""
    if not sys.platform.startswith("linux"):
        pytest.skip("the run-time path is checked on Linux")
    shutil.copytree(Path(armcheck.__file__).parent, tmp_path / "armcheck")
    run = subprocess.run(
        [sys.executable, "-c", "import armcheck"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode != 0
    last = run.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: libmujoco.so."), last
    assert "cannot open shared object file" in last
    assert "this armcheck was built with MuJoCo" in last and "armcheck[mujoco]" in last


# Two links in URDF and in MJCF (tests/mujoco_errors.rs's arm with the
# second link's centre of mass off the axes; B's second mass is M).
TWO_URDF = """<robot name="two">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0.2 0 1"/><axis xyz="0 1 0"/></joint>
</robot>"""
TWO_MJCF = """<mujoco><worldbody>
  <body name="a"><joint name="j1" axis="0 0 1"/>
    <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
    <body name="b" pos="0.2 0 1"><joint name="j2" axis="0 1 0"/>
      <inertial pos="0.5 0 0" mass="M" diaginertia="0.01 0.02 0.03"/></body></body>
</worldbody></mujoco>"""


@with_mujoco
def test_crosscheck_diff_and_simulate_read_mujoco(tmp_path: Path) -> None:
    """The checks see MuJoCo too: crosscheck compares it with the other
    models, diff(engine="mujoco") reads the file with MuJoCo's own URDF
    importer, simulate(plant="mujoco") steps it."""
    ur5 = armcheck.load(URDF / "ur5.urdf")
    crossed = armcheck.crosscheck(ur5, states=20)
    assert "mujoco" in crossed.to_json()
    diffed = armcheck.diff(URDF / "ur5.urdf", engine="mujoco")
    assert diffed.agree is True
    # An MJCF file as B (read by MuJoCo): the same two links, and then one
    # 10 % heavier, which diff finds.
    two = tmp_path / "two.urdf"
    two.write_text(TWO_URDF)
    for mass, agree in (("1", True), ("1.1", False)):
        b = tmp_path / "two.xml"
        b.write_text(TWO_MJCF.replace('mass="M"', f'mass="{mass}"'))
        assert armcheck.diff(two, b, states=5).agree is agree, mass
    planar = armcheck.load(URDF / "planar_2link.urdf")
    moved = armcheck.simulate(planar, [0, 0], [0.4, -0.3], plant="mujoco", duration=1.0)
    assert set(moved.metrics) == {"mujoco"}


@without_mujoco
def test_without_mujoco_the_error_says_how_to_get_it(ur5: armcheck.Model) -> None:
    how = r"pip install --config-settings=build-args='--features mujoco' './python\[mujoco\]'"
    with pytest.raises(armcheck.UnknownModelError, match="model 'mujoco' is not built in") as e:
        ur5.model("mujoco")
    assert "built without MuJoCo" in str(e.value)
    with pytest.raises(armcheck.UnknownModelError, match=how):
        ur5.model("mujoco")
    with pytest.raises(armcheck.CheckError, match="^engine 'mujoco': .*" + how):
        armcheck.diff(URDF / "ur5.urdf", engine="mujoco")
    with pytest.raises(armcheck.CheckError, match="^plant 'mujoco': .*" + how):
        armcheck.simulate(ur5.model("recursive"), np.zeros(6), np.full(6, 0.1), plant="mujoco")
    assert "mujoco" not in armcheck.model_names()

