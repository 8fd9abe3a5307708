"""Shared fixtures: the shipped arms (the repository's urdf/*.urdf) and
their Pinocchio models."""

from __future__ import annotations

import json
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import numpy as np
import pytest

import armcheck

URDF = Path(__file__).resolve().parents[2] / "urdf"
CLI = URDF.parent / "target" / "release" / "armcheck"


def pytest_sessionstart(session: pytest.Session) -> None:
    """The tests that compare with the CLI (target/release/armcheck) need it
    built with the package's engines: with MuJoCo in one and not in the
    other, crosscheck's and log-check's model lists, and the survey's rows,
    differ. Stops the run with what to build instead of failing them one by
    one."""
    if not CLI.exists():
        return
    out = subprocess.run(
        [str(CLI), "dynamics", str(URDF / "planar_2link.urdf"), "--q", "0,0", "--json"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    cli = list(json.loads(out)["models"])
    package = armcheck.model_names()
    if cli != package:
        feature = "with" if "mujoco" in package else "without"
        pytest.exit(
            f"{CLI} has the models {cli} but the package {package}: build the CLI "
            f"{feature} the feature `mujoco`, as the package was (cargo build --release"
            f"{' --features mujoco' if feature == 'with' else ''})",
            returncode=1,
        )


@dataclass(frozen=True)
class Arm:
    """A shipped URDF and the tip armcheck loads it with."""

    path: Path
    tip: Optional[str] = None

    @property
    def id(self) -> str:
        return self.path.stem + (f"@{self.tip}" if self.tip else "")


def shipped_arms() -> List[Arm]:
    """Every shipped URDF; the Panda, whose fingers branch at the hand, both
    to the hand (7 joints, fingers locked at 0) and to a finger (8)."""
    arms = []
    for path in sorted(URDF.glob("*.urdf")):
        if path.stem == "panda":
            arms += [Arm(path, "panda_hand"), Arm(path, "panda_leftfinger")]
        else:
            arms.append(Arm(path))
    return arms


ARMS = shipped_arms()


@pytest.fixture(params=ARMS, ids=[a.id for a in ARMS])
def arm(request: pytest.FixtureRequest) -> Arm:
    a: Arm = request.param
    return a


@pytest.fixture
def ur5() -> armcheck.Model:
    return armcheck.load(URDF / "ur5.urdf")


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261224)
