"""``diff``, ``log_check`` and ``identify`` return what the CLI's ``--json``
prints for the same inputs: same keys, same values."""

from __future__ import annotations

import json
import pickle
import subprocess
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import armcheck

from conftest import URDF

ROOT = URDF.parent
CLI = ROOT / "target" / "release" / "armcheck"
PLANAR = URDF / "planar_2link.urdf"
PANDA = URDF / "panda.urdf"
PANDA_LOG = ROOT / "tests" / "fixtures" / "panda_gaz2019" / "exciting_traj_1.csv"

needs_cli = pytest.mark.skipif(not CLI.exists(), reason="needs the CLI: cargo build --release")


def cli_json(*args: str) -> Dict[str, Any]:
    out = subprocess.run(
        [str(CLI), *args, "--json"], capture_output=True, text=True, check=False
    ).stdout
    document: Dict[str, Any] = json.loads(out)
    return document


def flipped_elbow(tmp_path: Path) -> Path:
    """The planar arm with the elbow's axis reversed (B of a diff)."""
    text = PLANAR.read_text()
    elbow = text.index('<joint name="elbow"')
    axis = text.index('<axis xyz="0 -1 0"/>', elbow)
    b = tmp_path / "flipped.urdf"
    b.write_text(text[:axis] + '<axis xyz="0 1 0"/>' + text[axis + len('<axis xyz="0 -1 0"/>') :])
    return b


@needs_cli
def test_diff_is_the_cli_json_and_names_the_flipped_axis(tmp_path: Path) -> None:
    b = flipped_elbow(tmp_path)
    result = armcheck.diff(PLANAR, b, states=5)
    assert result.to_dict() == cli_json("diff", str(PLANAR), str(b), "--states", "5")
    assert result.agree is False
    d = result.first_divergence
    assert (d["quantity"], d["cause"]) == ("axis", "axis-sign")
    assert pickle.loads(pickle.dumps(result)) == result


def test_diff_of_an_arm_with_itself_agrees_and_maps_names(tmp_path: Path) -> None:
    assert armcheck.diff(PLANAR, PLANAR, states=3).agree is True
    renamed = tmp_path / "renamed.urdf"
    renamed.write_text(PLANAR.read_text().replace('"elbow"', '"joint2"'))
    assert armcheck.diff(PLANAR, renamed, map={"elbow": "joint2"}, states=3).agree is True
    with pytest.raises(armcheck.CheckError, match=r'\["shoulder", "joint2"\] are not A'):
        armcheck.diff(PLANAR, renamed, states=3)


def test_diff_refuses_what_the_wheel_lacks_and_bad_options() -> None:
    # engine="mujoco": test_mujoco.py, with the package built with or without it.
    with pytest.raises(armcheck.CheckError, match="^engine 'rapier3d-urdf': the package does not read"):
        armcheck.diff(PLANAR, engine="rapier3d-urdf")
    with pytest.raises(armcheck.CheckError, match="^engine is 'mujoco' or 'rapier3d-urdf', not 'drake'$"):
        armcheck.diff(PLANAR, engine="drake")
    with pytest.raises(armcheck.CheckError, match="not both and not neither"):
        armcheck.diff(PLANAR)
    with pytest.raises(armcheck.CheckError, match="tolerance 0 is not a positive number"):
        armcheck.diff(PLANAR, PLANAR, tol=0.0)
    with pytest.raises(armcheck.CheckError, match="states 0 is not in"):
        armcheck.diff(PLANAR, PLANAR, states=0)
    with pytest.raises(armcheck.UrdfReadError, match="/nonexistent.urdf"):
        armcheck.diff("/nonexistent.urdf", PLANAR)


def short_log(tmp_path: Path, rows: int = 4000) -> Path:
    """The first `rows` rows of the Panda log (4,000: 3.4 s on its 1 ms grid; fast)."""
    lines = PANDA_LOG.read_text().splitlines()[: rows + 1]
    log = tmp_path / "panda_head.csv"
    log.write_text("\n".join(lines) + "\n")
    return log


@needs_cli
def test_log_check_is_the_cli_json_and_gives_the_torques(tmp_path: Path) -> None:
    log = short_log(tmp_path)
    panda = armcheck.load(PANDA, tip="panda_hand")
    result = armcheck.log_check(panda, log)
    expected = cli_json("log-check", str(PANDA), str(log), "--tip", "panda_hand")
    assert result.to_dict() == expected
    ran = [name for name, m in expected["models"].items() if "joints" in m]
    assert "recursive" in ran and sorted(result.predicted) == sorted(ran)
    samples = expected["samples"]
    assert result.t.shape == (samples,) and result.tau.shape == (samples, 7)
    # The predicted torques are the model's inverse dynamics of the log's
    # filtered states; the residual's RMS in the document is that of
    # measured minus predicted (1e-9 relative: the same sums in another order).
    residual = result.tau - result.predicted["recursive"]
    rms = np.sqrt(np.mean(residual**2, axis=0))
    reported = [j["residual_rms"] for j in expected["models"]["recursive"]["joints"]]
    np.testing.assert_allclose(rms, reported, rtol=1e-9)
    back = pickle.loads(pickle.dumps(result))
    assert back == result and np.array_equal(back.predicted["recursive"], result.predicted["recursive"])


def test_log_check_errors_name_the_log(tmp_path: Path) -> None:
    panda = armcheck.load(PANDA, tip="panda_hand")
    with pytest.raises(armcheck.CheckError, match="/nonexistent.csv"):
        armcheck.log_check(panda, "/nonexistent.csv")
    with pytest.raises(armcheck.UnknownModelError, match="nope"):
        armcheck.log_check(panda, short_log(tmp_path, 100), models="nope")


@needs_cli
def test_identify_is_the_cli_json_and_writes_the_same_urdf(tmp_path: Path) -> None:
    # 12,000 rows: fewer leave joint 7's friction offset unexcited.
    log = short_log(tmp_path, 12_000)
    panda = armcheck.load(PANDA, tip="panda_hand_tcp")
    ours, theirs = tmp_path / "py.urdf", tmp_path / "cli.urdf"
    result = armcheck.identify(panda, log, write_urdf=ours)
    expected = cli_json(
        "identify", str(PANDA), str(log), "--tip", "panda_hand_tcp", "--write-urdf", str(theirs)
    )
    got = result.to_dict()
    # `seconds` is the run's wall time, the written path is each one's own.
    for document, path in ((got, ours), (expected, theirs)):
        assert document.pop("urdf_written") == str(path)
        document.pop("seconds")
    assert got == expected
    assert ours.read_text() == theirs.read_text()
    assert armcheck.load(ours, tip="panda_hand_tcp").nq == 7


def test_identify_refuses_a_bad_option(tmp_path: Path) -> None:
    panda = armcheck.load(PANDA, tip="panda_hand_tcp")
    with pytest.raises(armcheck.CheckError, match=r"^validate-from = 1.5: a share of the log in \(0, 1\]$"):
        armcheck.identify(panda, short_log(tmp_path), validate_from=1.5)


def with_folder(document: Dict[str, Any], folder: Path) -> Dict[str, Any]:
    """`document` with `folder` (where it wrote) as OUT in its file list."""
    document["files"] = [f.replace(str(folder), "OUT") for f in document["files"]]
    return document


@needs_cli
def test_reproduce_is_the_cli_json_and_writes_the_same_report(tmp_path: Path) -> None:
    ours, theirs = tmp_path / "py", tmp_path / "cli"
    # Short runs: every part of the experiment, quickly (at dt = 1e-3 the
    # paper's gains make the plant run away).
    def short(out: Path, arm: "armcheck.Model | None" = None) -> armcheck.Result:
        return armcheck.reproduce(arm, out=out, dt=1e-4, duration=0.05, every=10)

    result = short(ours)
    expected = cli_json(
        "reproduce", "--out", str(theirs), "--dt", "1e-4", "--duration", "0.05", "--every", "10"
    )
    assert with_folder(result.to_dict(), ours) == with_folder(expected, theirs)
    assert (ours / "report.md").read_text() == (theirs / "report.md").read_text()
    assert sorted(p.name for p in ours.iterdir()) == sorted(p.name for p in theirs.iterdir())
    # The shipped arm is what reproduce runs on by default.
    arm = armcheck.load(URDF / "spherical_arm.urdf")
    again = short(tmp_path / "again", arm)
    assert with_folder(again.to_dict(), tmp_path / "again")["lqr"] == result.lqr


def test_reproduce_refuses_an_arm_of_another_form_and_bad_options(tmp_path: Path) -> None:
    with pytest.raises(armcheck.CheckError, match="3"):
        armcheck.reproduce(armcheck.load(URDF / "ur5.urdf"), out=tmp_path / "ur5")
    with pytest.raises(armcheck.CheckError, match="^dt = -1 must be positive and finite$"):
        armcheck.reproduce(out=tmp_path / "x", dt=-1.0)
    with pytest.raises(armcheck.CheckError, match="^every = 0"):
        armcheck.reproduce(out=tmp_path / "x", every=0)
