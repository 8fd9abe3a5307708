"""The checks return what the CLI's ``--json`` prints: same keys, same values."""

from __future__ import annotations

import json
import pickle
import subprocess
from pathlib import Path

import pytest

import armcheck

from conftest import URDF

ROOT = URDF.parent
CLI = ROOT / "target" / "release" / "armcheck"
PAPER_ARM = URDF / "spherical_arm.urdf"
PAPER_EQUATIONS = ROOT / "equations" / "paper.toml"


def cli_json(*args: str) -> object:
    out = subprocess.run(
        [str(CLI), *args, "--json"], capture_output=True, text=True, check=False
    ).stdout
    return json.loads(out)


@pytest.mark.skipif(not CLI.exists(), reason="needs the CLI: cargo build --release")
def test_audit_is_the_cli_json() -> None:
    result = armcheck.audit(armcheck.load(PAPER_ARM), PAPER_EQUATIONS, states=50)
    expected = cli_json("audit", str(PAPER_ARM), "--equations", str(PAPER_EQUATIONS), "--states", "50")
    assert result.to_dict() == expected
    assert json.loads(result.to_json()) == expected
    assert result.items == result.to_dict()["items"]
    verdicts = {item["verdict"] for item in result.items}
    assert "wrong" in verdicts and "holds" in verdicts  # the paper has misprints


def test_audit_defaults_to_the_paper_equations_and_pickles() -> None:
    result = armcheck.audit(armcheck.load(PAPER_ARM), states=20, families=2, family_states=10)
    assert result.command == "audit"
    assert result.equations == "equations/paper.toml"
    assert len(result.items) > 10
    back = pickle.loads(pickle.dumps(result))
    assert back == result and back.items == result.items
    assert json.loads(str(result)) == result.to_dict()
    with pytest.raises(AttributeError, match="audit result has no key 'nope'"):
        result.nope


def test_audit_errors_name_the_file(tmp_path: Path) -> None:
    bad = tmp_path / "mine.toml"
    bad.write_text('[[item]]\nid = "M11"\nterm = "M[1,1]"\nexpr = "m3*("\n')
    with pytest.raises(armcheck.CheckError, match=str(bad)):
        armcheck.audit(armcheck.load(PAPER_ARM), bad, states=10)
    with pytest.raises(armcheck.UnknownModelError):
        armcheck.audit(armcheck.load(PAPER_ARM), reference="nope", states=10)


@pytest.mark.skipif(not CLI.exists(), reason="needs the CLI: cargo build --release")
def test_crosscheck_is_the_cli_json() -> None:
    arm = URDF / "planar_2link.urdf"
    result = armcheck.crosscheck(armcheck.load(arm), states=20)
    assert result.to_dict() == cli_json("crosscheck", str(arm), "--states", "20")
    judged = [t for t in result.terms if t["errors"] is not None and t["agrees"] is not None]
    assert judged and all(t["agrees"] for t in judged)


@pytest.mark.skipif(not CLI.exists(), reason="needs the CLI: cargo build --release")
def test_lint_is_the_cli_json() -> None:
    arm = URDF / "ur5.urdf"
    result = armcheck.lint(arm)
    assert result.to_dict() == cli_json("lint", str(arm))
    assert {f["code"] for f in result.findings} >= {"joint.no-damping"}


def test_lint_names_an_unreadable_file() -> None:
    with pytest.raises(armcheck.CheckError, match="^/nonexistent.urdf: cannot read"):
        armcheck.lint("/nonexistent.urdf")


@pytest.mark.skipif(not CLI.exists(), reason="needs the CLI: cargo build --release")
def test_derive_is_the_cli_json_and_text() -> None:
    arm = URDF / "planar_2link.urdf"
    model = armcheck.load(arm)
    result = armcheck.derive(model, terms="M,G", symbols="mass,length")
    ours = result.to_dict()
    theirs = cli_json("derive", str(arm), "--terms", "M,G", "--symbols", "mass,length")
    assert isinstance(theirs, dict)
    # The derivation's wall time is the one key that differs run to run.
    assert ours["stats"].pop("seconds") >= 0 and theirs["stats"].pop("seconds") >= 0
    assert ours == theirs
    toml = armcheck.derive(model, terms="M,G", format="toml")
    printed = subprocess.run(
        [str(CLI), "derive", str(arm), "--terms", "M,G", "--format", "toml"],
        capture_output=True, text=True, check=True,
    ).stdout
    assert str(toml) == printed
    assert pickle.loads(pickle.dumps(toml)) == toml


def test_derive_refuses_an_unknown_format() -> None:
    model = armcheck.load(URDF / "planar_2link.urdf")
    with pytest.raises(armcheck.CheckError, match="format is toml, latex or markdown, not 'pdf'"):
        armcheck.derive(model, format="pdf")
