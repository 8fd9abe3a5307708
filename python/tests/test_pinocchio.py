"""armcheck's kernels against Pinocchio's on every shipped arm.

Pinocchio (the `pin` wheel) is an independent implementation of the same
algorithms in C++. Both work in f64; each result is accumulated over the
chain in O(n) operations per entry, so both carry rounding errors of a few
ε = 2.2e-16 times the result's scale, times the chain length (and, for ABA,
times the condition number of M). The tolerance, 1e-12 of the largest
entry's magnitude at that state (and never below 1e-12 absolute, for
results that are zero), leaves two to three orders of magnitude above that
rounding, and is a hundred million times below any modelling error (a wrong
inertia, a wrong axis: relative errors of 1e-4 and more).

ABA solves M(q) q̈ = τ − C v − G, so its forward error is bounded by the
textbook n·ε·κ(M) (Higham, Accuracy and Stability of Numerical Algorithms,
ch. 7), which exceeds 1e-12 on the 48-joint chain (κ(M) up to 1e5; measured
differences up to 2.7e-11): ABA is held to max(1e-12, n·ε·κ(M)) against
Pinocchio, and to 1e-12 on its backward error, rnea(q, v, aba(q, v, τ)) = τ,
which κ does not enlarge.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Dict, List, Tuple

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]
import pytest
from numpy.typing import NDArray

import armcheck

from conftest import Arm

STATES = 100
RTOL = 1e-12
EPS = float(np.finfo(np.float64).eps)

Vec = NDArray[np.float64]


class Peer:
    """Pinocchio's model of the arm, with armcheck's q mapped to its own."""

    def __init__(self, arm: Arm, model: armcheck.Model) -> None:
        self.model = pin.buildModelFromUrdf(str(arm.path))
        self.data = self.model.createData()
        names = list(self.model.names)
        self.joints = [names.index(n) for n in model.joint_names]
        # Pinocchio's continuous joint has nq = 2 (cos, sin), nv = 1.
        self.v_index = [self.model.joints[j].idx_v for j in self.joints]
        self.tip = self.model.getFrameId(model.tip)

    def q(self, q: Vec) -> Vec:
        out: Vec = np.array(pin.neutral(self.model), dtype=np.float64)
        for j, x in zip(self.joints, q):
            joint = self.model.joints[j]
            if joint.nq == 2:
                out[joint.idx_q : joint.idx_q + 2] = [np.cos(x), np.sin(x)]
            else:
                out[joint.idx_q] = x
        return out

    def v(self, v: Vec) -> Vec:
        out = np.zeros(self.model.nv)
        out[self.v_index] = v
        return out

    def vector(self, x: Vec) -> Vec:
        out: Vec = x[self.v_index]
        return out

    def matrix(self, m: Vec) -> Vec:
        out: Vec = m[np.ix_(self.v_index, self.v_index)]
        return out


def close(ours: Vec, theirs: Vec) -> float:
    """The largest difference relative to the larger result's scale."""
    scale = max(1.0, float(np.max(np.abs(theirs))))
    return float(np.max(np.abs(ours - theirs))) / scale


def random_states(
    model: armcheck.Model, rng: np.random.Generator
) -> List[Tuple[Vec, Vec, Vec]]:
    n = model.nq
    return [
        (rng.uniform(-np.pi, np.pi, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n))
        for _ in range(STATES)
    ]


def test_kernels_agree_with_pinocchio(arm: Arm, rng: np.random.Generator) -> None:
    model = armcheck.load(arm.path, tip=arm.tip)
    peer = Peer(arm, model)
    pm, pd = peer.model, peer.data
    worst: Dict[str, float] = {}

    def check(name: str, ours: Vec, theirs: Vec, tol: float = RTOL) -> None:
        """Records the difference in units of the tolerance."""
        worst[name] = max(worst.get(name, 0.0), close(ours, theirs) / tol)

    for q, v, a in random_states(model, rng):
        pq, pv, pa = peer.q(q), peer.v(v), peer.v(a)
        tau = armcheck.rnea(model, q, v, a)
        check("rnea", tau, peer.vector(pin.rnea(pm, pd, pq, pv, pa)))
        check("crba", armcheck.crba(model, q), peer.matrix(pin.crba(pm, pd, pq)))
        check(
            "gravity",
            armcheck.gravity(model, q),
            peer.vector(pin.computeGeneralizedGravity(pm, pd, pq)),
        )
        check(
            "nonlinear_effects",
            armcheck.nonlinear_effects(model, q, v),
            peer.vector(pin.nonLinearEffects(pm, pd, pq, pv)),
        )
        qdd = armcheck.aba(model, q, v, tau)
        check("rnea(aba) = tau", armcheck.rnea(model, q, v, qdd), tau)
        if pm.nv == model.nv:
            # ABA needs every joint: a joint Pinocchio keeps free (a finger
            # armcheck locks) would move under the torques.
            kappa = float(np.linalg.cond(armcheck.crba(model, q)))
            tol = max(RTOL, model.nq * EPS * kappa)
            check("aba", qdd, pin.aba(pm, pd, pq, pv, peer.v(tau)), tol)
        check(
            "coriolis_matrix · v",
            armcheck.coriolis_matrix(model, q, v) @ v,
            peer.vector(pin.computeCoriolisMatrix(pm, pd, pq, pv)) @ v
            if pm.nv == model.nv
            else peer.vector(pin.nonLinearEffects(pm, pd, pq, pv))
            - peer.vector(pin.computeGeneralizedGravity(pm, pd, pq)),
        )
        pin.framesForwardKinematics(pm, pd, pq)
        check("fk", armcheck.fk(model, q), pd.oMf[peer.tip].homogeneous)
        jac = pin.computeFrameJacobian(pm, pd, pq, peer.tip, pin.LOCAL_WORLD_ALIGNED)
        check("jacobian", armcheck.jacobian(model, q), jac[:, peer.v_index])
    bad = {k: w for k, w in worst.items() if not w <= 1.0}
    assert not bad, f"{arm.id}: worst differences in units of the tolerance {worst}"


def test_a_wrong_inertia_is_seen(rng: np.random.Generator) -> None:
    """The comparison can fail: the UR5 with its forearm 1 % heavier
    differs from Pinocchio's reading of the true file far beyond RTOL."""
    from conftest import URDF

    text = (URDF / "ur5.urdf").read_text()
    heavier = text.replace('<mass value="2.275"/>', '<mass value="2.29775"/>', 1)
    assert heavier != text
    model = armcheck.loads(heavier)
    peer = Peer(Arm(URDF / "ur5.urdf"), model)
    q = rng.uniform(-np.pi, np.pi, model.nq)
    ours = armcheck.crba(model, q)
    theirs = peer.matrix(pin.crba(peer.model, peer.data, peer.q(q)))
    assert close(ours, theirs) > 1e-4


@pytest.mark.parametrize("name", ["lagrange-euler", "rapier"])
def test_other_models_agree_on_the_ur5(
    ur5: armcheck.Model, name: str, rng: np.random.Generator
) -> None:
    """The same arm through another of armcheck's models, by name: the
    Lagrange-Euler sums (products of 4 × 4 transforms) and Rapier's
    multibody (which inverts world-frame inertias by cofactors, an error of
    κ²ε with κ a link's moment ratio, and steps its accelerations) round
    differently from the recursive algorithms; 1e-10 of the scale bounds
    both on the UR5 (measured: 3e-16 for Lagrange-Euler, up to 7e-13 for
    Rapier's τ), still six orders below a modelling error."""
    other = ur5.model(name)
    assert other.model_name == name
    kernels: Dict[str, Callable[[armcheck.Model, Vec, Vec, Vec], Vec]] = {
        "rnea": lambda m, q, v, a: m.rnea(q, v, a),
        "crba": lambda m, q, v, a: m.crba(q),
        "gravity": lambda m, q, v, a: m.gravity(q),
        "nonlinear_effects": lambda m, q, v, a: m.nonlinear_effects(q, v),
    }
    for q, v, a in random_states(ur5, rng)[:20]:
        for kernel, f in kernels.items():
            assert close(f(other, q, v, a), f(ur5, q, v, a)) <= 1e-10, kernel


def upper_to_full(m: Vec) -> Vec:
    """Pinocchio's M⁻¹ has its upper triangle only."""
    out: Vec = np.triu(m) + np.triu(m, 1).T
    return out


def test_derivatives_agree_with_pinocchio(arm: Arm, rng: np.random.Generator) -> None:
    """∂τ/∂(q, v) of RNEA, ∂q̈/∂(q, v, τ) of ABA and M⁻¹ against
    Pinocchio's computeRNEADerivatives, computeABADerivatives and
    computeMinverse (Carpentier & Mansard's algorithms; armcheck's are its
    own, in base coordinates). The RNEA derivatives are sums over the chain
    like RNEA itself, rounded to a few n ε of their scale: held to 1e-10 of
    it, two orders above what was measured and six below a wrong term.
    M⁻¹ and the ABA derivatives (−M⁻¹ ∂τ) carry κ(M) as ABA does: held to
    max(1e-10, n ε κ(M)). With fingers locked (the Panda to its hand)
    Pinocchio's model has more joints: its ∂τ/∂(q, v) of the arm's joints,
    at the fingers' rest, are still ours, but its M⁻¹ is of a larger M."""
    model = armcheck.load(arm.path, tip=arm.tip)
    peer = Peer(arm, model)
    pm, pd = peer.model, peer.data
    worst: Dict[str, float] = {}
    tol = 1e-10

    def check(name: str, ours: Vec, theirs: Vec, tol: float = tol) -> None:
        worst[name] = max(worst.get(name, 0.0), close(ours, theirs) / tol)

    for q, v, a in random_states(model, rng)[:20]:
        pq, pv, pa = peer.q(q), peer.v(v), peer.v(a)
        dq, dv = armcheck.rnea_derivatives(model, q, v, a)
        theirs = pin.computeRNEADerivatives(pm, pd, pq, pv, pa)
        check("dtau_dq", dq, peer.matrix(theirs[0]))
        check("dtau_dv", dv, peer.matrix(theirs[1]))
        if pm.nv != model.nv:
            continue
        kappa = float(np.linalg.cond(armcheck.crba(model, q)))
        aba_tol = max(tol, model.nq * EPS * kappa)
        tau = armcheck.rnea(model, q, v, a)
        ddq_dq, ddq_dv, minv = armcheck.aba_derivatives(model, q, v, tau)
        theirs = pin.computeABADerivatives(pm, pd, pq, pv, peer.v(tau))
        check("ddq_dq", ddq_dq, theirs[0], aba_tol)
        check("ddq_dv", ddq_dv, theirs[1], aba_tol)
        check("ddq_dtau", minv, upper_to_full(theirs[2]), aba_tol)
        ours = armcheck.minverse(model, q)
        check("minverse", ours, upper_to_full(pin.computeMinverse(pm, pd, pq)), aba_tol)
        check("minverse symmetric", ours, ours.T, aba_tol)
    bad = {k: w for k, w in worst.items() if not w <= 1.0}
    assert not bad, f"{arm.id}: worst differences in units of the tolerance {worst}"


def test_batched_derivatives_are_the_single_ones(ur5: armcheck.Model, rng: np.random.Generator) -> None:
    """A batch of states gives, per row, the one-state results bit for bit."""
    states = random_states(ur5, rng)[:5]
    q, v, a = (np.array([s[i] for s in states]) for i in range(3))
    dq, dv = armcheck.rnea_derivatives(ur5, q, v, a)
    assert dq.shape == (5, 6, 6) and dv.shape == (5, 6, 6)
    for k in range(5):
        one_dq, one_dv = armcheck.rnea_derivatives(ur5, q[k], v[k], a[k])
        assert np.array_equal(dq[k], one_dq) and np.array_equal(dv[k], one_dv)
    minv = armcheck.minverse(ur5, q)
    assert minv.shape == (5, 6, 6)
    assert np.array_equal(minv[2], armcheck.minverse(ur5, q[2]))


def test_the_identified_urdf_loads_in_pinocchio(tmp_path: Path, rng: np.random.Generator) -> None:
    """``identify --write-urdf`` on the real Panda log (default options):
    Pinocchio's reading of the written file gives armcheck's torques on it,
    to RTOL (both read the same inertials; the fingers, kept as their own
    links, sit at rest in Pinocchio and are locked at 0 in armcheck). The
    comparison can fail: Pinocchio's reading of the nominal URDF is far from
    armcheck's identified arm (the fit moved every link)."""
    from conftest import URDF

    log = URDF.parent / "tests" / "fixtures" / "panda_gaz2019" / "exciting_traj_1.csv"
    nominal = Arm(URDF / "panda.urdf", "panda_hand")
    written = Arm(tmp_path / "panda_identified.urdf", "panda_hand")
    found = armcheck.identify(armcheck.load(nominal.path, tip=nominal.tip), log, write_urdf=written.path)
    assert all(link["consistent"] for link in found.links)
    model = armcheck.load(written.path, tip=written.tip)
    peer, other = Peer(written, model), Peer(nominal, model)
    worst, apart = 0.0, 0.0
    for q, v, a in random_states(model, rng):
        tau = armcheck.rnea(model, q, v, a)
        pq, pv, pa = peer.q(q), peer.v(v), peer.v(a)
        worst = max(worst, close(tau, peer.vector(pin.rnea(peer.model, peer.data, pq, pv, pa))))
        theirs = pin.rnea(other.model, other.data, other.q(q), other.v(v), other.v(a))
        apart = max(apart, close(tau, other.vector(theirs)))
    print(f"identified Panda: Pinocchio against armcheck {worst:.1e}, nominal against identified {apart:.1e}")
    assert worst <= RTOL
    assert apart > 1e-3
