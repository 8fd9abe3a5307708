"""``simulate`` returns what the CLI's ``simulate --json`` prints for the
same inputs (same keys, same values), its text is the CLI's, and its
trajectories are the runs' samples."""

from __future__ import annotations

import json
import pickle
import subprocess
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import armcheck

from conftest import URDF

ROOT = URDF.parent
CLI = ROOT / "target" / "release" / "armcheck"
PLANAR = URDF / "planar_2link.urdf"
PAPER_ARM = URDF / "spherical_arm.urdf"

needs_cli = pytest.mark.skipif(not CLI.exists(), reason="needs the CLI: cargo build --release")


def cli(*args: str) -> str:
    return subprocess.run(
        [str(CLI), "simulate", *args], capture_output=True, text=True, check=True
    ).stdout


def files_as(document: Dict[str, Any], folder: Path) -> Dict[str, Any]:
    """`document` with `folder` (where it wrote) as OUT in its file list."""
    document["files"] = [f.replace(str(folder), "OUT") for f in document["files"]]
    return document


@needs_cli
def test_simulate_is_the_cli_json_and_text() -> None:
    """The defaults (both controllers on both plants), on the paper's arm
    (the paper's weights) and on the planar arm (the arm's own weights)."""
    for path, start, goal in [
        (PAPER_ARM, [0.0, 0.0, 0.0], [0.5, 0.5, 0.5]),
        (PLANAR, [0.0, 0.0], [0.4, -0.3]),
    ]:
        args = [str(path), "--from", ",".join(map(str, start)), "--to", ",".join(map(str, goal))]
        args += ["--duration", "0.5"]
        result = armcheck.simulate(armcheck.load(path), start, goal, duration=0.5)
        assert result.command == "simulate"
        assert result.to_dict() == json.loads(cli(*args, "--json"))
        assert str(result) == cli(*args)
        assert set(result.metrics) == {"analytic", "rapier"}
        assert set(result.metrics["analytic"]) == {"lqr", "pid"}


@needs_cli
def test_simulate_options_are_the_cli_options(tmp_path: Path) -> None:
    """Each keyword is its option: the PID's gains, its tuning rule, the
    LQR weights with saturation on one plant, the files written."""
    m = armcheck.load(PLANAR)
    base = [str(PLANAR), "--from", "0,0", "--to", "0.4,-0.3"]
    cases: List[Any] = [
        (
            dict(kp=[50, 40], ki=[1, 1], kd=[10, 8], duration=1.0),
            ["--kp", "50,40", "--ki", "1,1", "--kd", "10,8", "--duration", "1"],
        ),
        (
            dict(controller="pid", plant="analytic", pid_omega=5.0, pid_zeta=0.9, pid_rule="per-joint"),
            ["--controller", "pid", "--plant", "analytic", "--pid-omega", "5", "--pid-zeta", "0.9"]
            + ["--pid-rule", "per-joint"],
        ),
        (
            dict(controller="lqr", plant="rapier", q_diag=[100, 100, 1, 1], r_diag=[1, 2], saturation=True),
            ["--controller", "lqr", "--plant", "rapier", "--q-diag", "100,100,1,1", "--r-diag", "1,2"]
            + ["--saturation"],
        ),
        (
            dict(controller="pid", plant="analytic", pid_rule="decoupled"),
            ["--controller", "pid", "--plant", "analytic", "--pid-rule", "decoupled"],
        ),
        (dict(dt=1e-3, duration=0.5), ["--dt", "1e-3", "--duration", "0.5"]),
    ]
    for kwargs, flags in cases:
        result = armcheck.simulate(m, [0, 0], [0.4, -0.3], **kwargs)
        assert result.to_dict() == json.loads(cli(*base, *flags, "--json")), flags
    ours, theirs = tmp_path / "py", tmp_path / "cli"
    result = armcheck.simulate(m, [0, 0], [0.4, -0.3], duration=0.5, out=ours, every=10)
    expected = json.loads(cli(*base, "--duration", "0.5", "--out", str(theirs), "--every", "10", "--json"))
    assert files_as(result.to_dict(), ours) == files_as(expected, theirs)
    assert result.every == 10
    assert sorted(p.name for p in ours.iterdir()) == sorted(p.name for p in theirs.iterdir())
    for name in ("run_analytic_lqr.csv", "pid_response.svg"):
        assert (ours / name).read_bytes() == (theirs / name).read_bytes()


@needs_cli
def test_the_model_is_the_design_model() -> None:
    """The model's dynamics model designs the LQR and drives the analytic
    plant: ``m.model("lagrange-euler")`` is ``--model lagrange-euler``."""
    m = armcheck.load(PAPER_ARM).model("lagrange-euler")
    result = armcheck.simulate(m, [0.1, 0.2, 0.3], [0.5, 0.5, 0.5], duration=0.3, plant="analytic")
    args = [str(PAPER_ARM), "--from", "0.1,0.2,0.3", "--to", "0.5,0.5,0.5", "--duration", "0.3"]
    args += ["--plant", "analytic"]
    assert result.to_dict() == json.loads(cli(*args, "--model", "lagrange-euler", "--json"))
    assert result.to_dict() != json.loads(cli(*args, "--json"))


@needs_cli
def test_tool_positions_are_solved_as_the_cli_solves_them() -> None:
    """``from_xyz``/``to_xyz`` and ``branch`` are ``--from-xyz``/``--to-xyz``
    and ``--branch``: the paper's arm by its closed form, the planar arm by
    damped least squares."""
    arm = armcheck.load(PAPER_ARM)
    result = armcheck.simulate(
        arm, [0.0, 0.0, 0.0], to_xyz=[0.1, 0.1, 0.2], branch="elbow-up", duration=0.3, controller="lqr"
    )
    args = [str(PAPER_ARM), "--from", "0,0,0", "--to-xyz", "0.1,0.1,0.2", "--branch", "elbow-up"]
    args += ["--duration", "0.3", "--controller", "lqr"]
    assert result.to_dict() == json.loads(cli(*args, "--json"))
    planar = armcheck.load(PLANAR)
    result = armcheck.simulate(planar, from_xyz=[0.5, 0.0, 0.3], goal=[0.4, -0.3], duration=0.3)
    args = [str(PLANAR), "--from-xyz", "0.5,0,0.3", "--to", "0.4,-0.3", "--duration", "0.3"]
    assert result.to_dict() == json.loads(cli(*args, "--json"))


def test_trajectories_are_the_runs_samples() -> None:
    """Every sample (``every_sample``): t from 0 to the duration at the
    chosen step, q from the start towards the goal, the torque's peak the
    document's; the figure decimation keeps a subset of those samples,
    the peak among them (it keeps every extreme)."""
    m = armcheck.load(PLANAR)
    start, goal = np.array([0.0, 0.0]), np.array([0.4, -0.3])
    every = armcheck.simulate(m, start, goal, duration=0.5, every_sample=True)
    decimated = armcheck.simulate(m, start, goal, duration=0.5)
    assert every.to_dict() == decimated.to_dict()
    for plant in ("analytic", "rapier"):
        for controller in ("lqr", "pid"):
            run = every.trajectories[plant][controller]
            dt = every.step["dt"]
            steps = round(0.5 / dt)
            assert run["t"].shape == (steps + 1,)
            assert run["q"].shape == run["qd"].shape == run["tau"].shape == (steps + 1, 2)
            # t is k·dt, summed or multiplied: within a few ulps of 0.5.
            assert run["t"][0] == 0.0 and abs(run["t"][-1] - 0.5) < 1e-12
            assert np.array_equal(run["q"][0], start) and np.array_equal(run["qd"][0], [0, 0])
            peaks = np.abs(run["tau"]).max(axis=0)
            metrics = every.metrics[plant][controller]["joints"]
            assert list(peaks) == [j["peak_torque_nm"] for j in metrics]
            kept = decimated.trajectories[plant][controller]
            assert len(kept["t"]) < len(run["t"])
            rows = np.searchsorted(run["t"], kept["t"])
            assert np.array_equal(run["t"][rows], kept["t"])
            assert np.array_equal(run["q"][rows], kept["q"])
            assert np.array_equal(run["tau"][rows], kept["tau"])
            assert list(np.abs(kept["tau"]).max(axis=0)) == list(peaks)
    back = pickle.loads(pickle.dumps(decimated))
    assert back == decimated and str(back) == str(decimated)


def test_simulate_refuses_bad_options(tmp_path: Path) -> None:
    m = armcheck.load(PLANAR)
    with pytest.raises(armcheck.SizeError, match="start"):
        armcheck.simulate(m, [0, 0, 0], [0.4, -0.3])
    with pytest.raises(armcheck.SizeError, match="goal must be a vector"):
        armcheck.simulate(m, [0, 0], [[0.4, -0.3]])
    with pytest.raises(armcheck.CheckError, match="^--controller is lqr, pid or both, not 'mpc'$"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], controller="mpc")
    with pytest.raises(armcheck.CheckError, match="^--plant is analytic, rapier or both, not 'drake'$"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], plant="drake")
    with pytest.raises(armcheck.CheckError, match="^give all of --kp, --ki and --kd, or none$"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], kp=[1, 1])
    with pytest.raises(armcheck.CheckError, match="^--pid-omega tunes the PID rule"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], kp=[1, 1], ki=[1, 1], kd=[1, 1], pid_omega=3.0)
    with pytest.raises(armcheck.CheckError, match="^pid_rule is 'computed-torque', 'decoupled' or 'per-joint'"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], pid_rule="pole-placement")
    with pytest.raises(armcheck.CheckError, match="^--q-diag has 3 values; 2 × 2 are needed$"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], q_diag=[1, 2, 3])
    with pytest.raises(armcheck.CheckError, match="^dt = 0 must be positive and finite$"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], dt=0.0)
    with pytest.raises(armcheck.CheckError, match="^every = 0"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], out=tmp_path / "x", every=0)
    with pytest.raises(armcheck.SizeError, match="--kp"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], kp=[1, 1, 1], ki=[1, 1], kd=[1, 1])
    with pytest.raises(armcheck.ControlError, match="Kp"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], kp=[1, -1], ki=[1, 1], kd=[1, 1])
    assert issubclass(armcheck.ControlError, armcheck.CheckError)
    with pytest.raises(armcheck.CheckError, match="^give start or from_xyz$"):
        armcheck.simulate(m, goal=[0.4, -0.3])
    with pytest.raises(armcheck.CheckError, match="^give goal or to_xyz, not both$"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], to_xyz=[0.1, 0.1, 0.0])
    with pytest.raises(armcheck.SizeError, match=r"^to_xyz has 2 values; 3 are needed"):
        armcheck.simulate(m, [0, 0], to_xyz=[0.1, 0.1])
    with pytest.raises(armcheck.CheckError, match="^unknown branch 'elbow-left'"):
        armcheck.simulate(m, [0, 0], [0.4, -0.3], branch="elbow-left")
    # The CLI's hint about units: a target 100× beyond the reach (here 1 m).
    with pytest.raises(armcheck.CheckError, match=r"^to_xyz: .*were these millimetres\?\)$"):
        armcheck.simulate(m, [0, 0], to_xyz=[500.0, 300.0, 0.0])


def excitation(folder: Path) -> Path:
    """A short exciting trajectory of the planar arm, by ``armcheck excite``."""
    csv = folder / "excite.csv"
    subprocess.run(
        [str(CLI), "excite", str(PLANAR), "--period", "1", "--harmonics", "2", "--iterations", "20", "-o", str(csv)],
        capture_output=True,
        check=True,
    )
    return csv


@needs_cli
def test_follow_is_simulate_follow(tmp_path: Path) -> None:
    """``follow`` returns what ``simulate --follow --json`` prints (same
    keys, same values), its text, the same CSV files; each plant's kept
    samples start at the reference's first sample and stay near it."""
    reference = excitation(tmp_path)
    m = armcheck.load(PLANAR)
    base = [str(PLANAR), "--follow", str(reference)]
    cases: List[Any] = [
        (dict(), []),
        (dict(plant="analytic", duration=0.5, pid_omega=20.0, pid_zeta=0.8), ["--plant", "analytic", "--duration", "0.5"]
         + ["--pid-omega", "20", "--pid-zeta", "0.8"]),
        (dict(dt=2e-4, saturation=True), ["--dt", "2e-4", "--saturation"]),
    ]
    for kwargs, flags in cases:
        result = armcheck.follow(m, reference, **kwargs)
        assert result.command == "simulate"
        assert result.to_dict() == json.loads(cli(*base, *flags, "--json")), flags
        assert str(result) == cli(*base, *flags), flags
    ours, theirs = tmp_path / "py", tmp_path / "cli"
    result = armcheck.follow(m, reference, out=ours, every=7)
    expected = json.loads(cli(*base, "--out", str(theirs), "--every", "7", "--json"))
    assert files_as(result.to_dict(), ours) == files_as(expected, theirs)
    for name in ("run_analytic_follow.csv", "run_rapier_follow.csv"):
        assert (ours / name).read_bytes() == (theirs / name).read_bytes()
    first = np.loadtxt(reference, delimiter=",", skiprows=1, max_rows=1)
    for plant in ("analytic", "rapier"):
        run = result.trajectories[plant]
        assert run["q"].shape == run["qd"].shape == run["tau"].shape == (len(run["t"]), 2)
        # Every 7th of the 1 s at dt = 1e-4 (10,001 samples), and the last.
        assert len(run["t"]) == 10_000 // 7 + 2
        assert np.array_equal(run["q"][0], first[1:3])
        # Tracking within the document's worst error, which is small.
        assert result.tracking[plant]["worst_max"] < 1e-2
    back = pickle.loads(pickle.dumps(result))
    assert back == result and str(back) == str(result)


def test_follow_refuses_bad_input(tmp_path: Path) -> None:
    m = armcheck.load(PLANAR)
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1,q2,qd1,qd2,qdd1,qdd2\n0,0,0,0,0,0,nan\n")
    with pytest.raises(armcheck.CheckError, match="bad.csv"):
        armcheck.follow(m, bad)
    with pytest.raises(armcheck.CheckError, match="missing.csv"):
        armcheck.follow(m, tmp_path / "missing.csv")
    with pytest.raises(armcheck.CheckError, match="^dt = 0 must be positive and finite$"):
        armcheck.follow(m, bad, dt=0.0)
    with pytest.raises(armcheck.CheckError, match="^--plant is analytic, rapier or both, not 'drake'$"):
        armcheck.follow(m, excitation(tmp_path), plant="drake")
    with pytest.raises(armcheck.CheckError, match="is longer$"):
        armcheck.follow(m, excitation(tmp_path), duration=5.0)
