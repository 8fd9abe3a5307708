"""``html=PATH`` of the checks and ``armcheck.view``: the page written is the
one the CLI's ``--html`` (and ``armcheck view``) writes for the same input,
byte for byte (both are the library's ``armcheck::view`` pages of the same
report; a page has no time stamp and no wall time)."""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Callable, List

import pytest

import armcheck

from conftest import CLI, URDF

ROOT = URDF.parent
PLANAR = URDF / "planar_2link.urdf"
PAPER_ARM = URDF / "spherical_arm.urdf"
PANDA = URDF / "panda.urdf"
PANDA_LOG = ROOT / "tests" / "fixtures" / "panda_gaz2019" / "exciting_traj_1.csv"

needs_cli = pytest.mark.skipif(not CLI.exists(), reason="needs the CLI: cargo build --release")


def cli_page(tmp_path: Path, args: List[str], flag: str = "--html") -> bytes:
    """The page the CLI writes for ``args``."""
    page = tmp_path / "cli.html"
    subprocess.run([str(CLI), *args, flag, str(page)], capture_output=True, check=False)
    assert page.exists(), f"the CLI wrote no page for {args}"
    return page.read_bytes()


def python_page(tmp_path: Path, write: Callable[[Path], object]) -> bytes:
    page = tmp_path / "py.html"
    write(page)
    assert page.exists()
    return page.read_bytes()


def head_of_log(tmp_path: Path, rows: int) -> Path:
    lines = PANDA_LOG.read_text().splitlines()[: rows + 1]
    log = tmp_path / "panda_head.csv"
    log.write_text("\n".join(lines) + "\n")
    return log


@needs_cli
def test_view_writes_the_clis_page(tmp_path: Path) -> None:
    panda = armcheck.load(PANDA, tip="panda_hand")
    q = [0.1, -0.4, 0.2, -1.5, 0.0, 1.2, 0.3]
    ours = python_page(tmp_path, lambda p: armcheck.view(panda, p, q=q))
    theirs = cli_page(
        tmp_path, ["view", str(PANDA), "--tip", "panda_hand", "--q", ",".join(map(str, q))], "-o"
    )
    assert ours == theirs
    assert ours.startswith(b"<!DOCTYPE html>") or ours.lower().startswith(b"<!doctype html>")
    # The page can differ: another pose is another page.
    other = tmp_path / "other.html"
    armcheck.view(panda, other)
    assert other.read_bytes() != ours


@needs_cli
def test_lint_and_diff_write_the_clis_pages(tmp_path: Path) -> None:
    ours = python_page(tmp_path, lambda p: armcheck.lint(PANDA, tip="panda_hand", html=p))
    assert ours == cli_page(tmp_path, ["lint", str(PANDA), "--tip", "panda_hand"])
    text = PLANAR.read_text()
    b = tmp_path / "heavier.urdf"
    b.write_text(text.replace('<mass value="2.0"/>', '<mass value="2.5"/>', 1))
    assert b.read_text() != text
    ours = python_page(tmp_path, lambda p: armcheck.diff(PLANAR, b, states=5, html=p))
    assert ours == cli_page(tmp_path, ["diff", str(PLANAR), str(b), "--states", "5"])


@needs_cli
def test_crosscheck_and_simulate_write_the_clis_pages(tmp_path: Path) -> None:
    planar = armcheck.load(PLANAR)
    ours = python_page(tmp_path, lambda p: armcheck.crosscheck(planar, states=20, html=p))
    assert ours == cli_page(tmp_path, ["crosscheck", str(PLANAR), "--states", "20"])
    ours = python_page(
        tmp_path, lambda p: armcheck.simulate(planar, [0, 0], [0.4, -0.3], duration=0.5, html=p)
    )
    theirs = cli_page(
        tmp_path, ["simulate", str(PLANAR), "--from", "0,0", "--to", "0.4,-0.3", "--duration", "0.5"]
    )
    assert ours == theirs


@needs_cli
def test_log_check_and_identify_write_the_clis_pages(tmp_path: Path) -> None:
    # 12,000 rows: fewer leave joint 7's friction offset unexcited (identify).
    log = head_of_log(tmp_path, 12_000)
    panda = armcheck.load(PANDA, tip="panda_hand_tcp")
    tip = ["--tip", "panda_hand_tcp"]
    ours = python_page(tmp_path, lambda p: armcheck.log_check(panda, log, html=p))
    assert ours == cli_page(tmp_path, ["log-check", str(PANDA), str(log), *tip])
    ours = python_page(tmp_path, lambda p: armcheck.identify(panda, log, html=p))
    assert ours == cli_page(tmp_path, ["identify", str(PANDA), str(log), *tip])


@needs_cli
def test_reproduce_writes_the_clis_page(tmp_path: Path) -> None:
    short = ["--dt", "1e-4", "--duration", "0.05", "--every", "10"]
    ours = python_page(
        tmp_path,
        lambda p: armcheck.reproduce(out=tmp_path / "py", dt=1e-4, duration=0.05, every=10, html=p),
    )
    assert ours == cli_page(tmp_path, ["reproduce", "--out", str(tmp_path / "cli"), *short])


def test_a_page_needs_the_models_file(tmp_path: Path) -> None:
    """A model read from a string has no file for the page to read."""
    model = armcheck.loads(PLANAR.read_text())
    with pytest.raises(armcheck.UrdfReadError, match="<string>"):
        armcheck.view(model, tmp_path / "page.html")
    assert not (tmp_path / "page.html").exists()
    with pytest.raises(armcheck.SizeError, match="^q has 3 values"):
        armcheck.view(armcheck.load(PLANAR), tmp_path / "page.html", q=[0, 0, 0])
