"""Check my arm: a notebook-style tour of armcheck from Python.

Run it as a script (``python check_my_arm.py [URDF]``, the UR5 shipped in
the repository by default) or cell by cell (the ``# %%`` markers) in an
editor that runs cells. CI runs it.
"""

# %% Load the arm: the chain root -> tip, one value per moving joint in q.
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import armcheck

path = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parents[2] / "urdf" / "ur5.urdf"
m = armcheck.load(path)
info = m.info()
print(f"{m.name}: {m.nq} joints {m.joint_names}, tip {m.tip}, moving mass {info['moving_mass']:.3f} kg")

# %% The three-line use: M(q), torques, accelerations.
rng = np.random.default_rng(0)
q, v, a = rng.uniform(-1, 1, (3, m.nq))
M = armcheck.crba(m, q)
tau = armcheck.rnea(m, q, v, a)
print("M(q) diagonal:", np.round(np.diag(M), 6))
print("eigenvalues of M(q) all positive:", bool(np.all(np.linalg.eigvalsh(M) > 0)))
print("aba(rnea(a)) gives a back to", f"{np.max(np.abs(armcheck.aba(m, q, v, tau) - a)):.1e}")

# %% The same terms from independent models of the same URDF.
for name in ["lagrange-euler", "rapier"]:
    other = m.model(name)
    dM = np.max(np.abs(other.crba(q) - M)) / np.max(np.abs(M))
    dtau = np.max(np.abs(other.rnea(q, v, a) - tau)) / max(1.0, np.max(np.abs(tau)))
    print(f"{name:>15} vs recursive: M differs by {dM:.1e}, tau by {dtau:.1e} (relative)")

# %% A batch: one row per state, on every core, bit-identical to a loop.
qs, vs, as_ = rng.uniform(-1, 1, (3, 10_000, m.nq))
started = time.perf_counter()
taus = armcheck.rnea(m, qs, vs, as_)
elapsed = time.perf_counter() - started
loop = np.stack([armcheck.rnea(m, qs[k], vs[k], as_[k]) for k in range(100)])
print(f"10,000 states in {elapsed * 1e3:.1f} ms; first 100 equal to a loop: {np.array_equal(taus[:100], loop)}")

# %% A closed-loop move under LQR, as `armcheck simulate --json` reports it.
move = armcheck.simulate(m, np.zeros(m.nq), np.full(m.nq, 0.2), controller="lqr", plant="analytic", duration=1.0)
joints = move.metrics["analytic"]["lqr"]["joints"]
settling = [j["settling_time_s"] for j in joints]
print("settling times (s):", [None if s is None else round(s, 3) for s in settling])
run = move.trajectories["analytic"]["lqr"]
print(f"q at t = {run['t'][-1]:.1f} s:", np.round(run["q"][-1], 4))

# %% Errors name the culprit, in classes Python expects.
try:
    armcheck.crba(m, np.zeros(m.nq + 1))
except armcheck.SizeError as e:  # also a ValueError
    print("SizeError:", e)
try:
    m.model("closed-form")
except armcheck.ModelDoesNotFitError as e:
    print("ModelDoesNotFitError:", str(e)[:100], "...")
