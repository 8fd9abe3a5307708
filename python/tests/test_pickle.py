"""Models pickle as their URDF text, load options and model name, and
unpickle to a model that gives the same bits (so multiprocessing and Ray
can ship them)."""

from __future__ import annotations

import multiprocessing
import pickle

import numpy as np

import armcheck

from conftest import URDF


def test_a_model_round_trips(rng: np.random.Generator) -> None:
    model = armcheck.load(
        URDF / "panda.urdf",
        tip="panda_hand",
        lock={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.01},
        gravity=[0.0, 0.5, -9.8],
    ).model("lagrange-euler")
    back = pickle.loads(pickle.dumps(model))
    assert isinstance(back, armcheck.Model)
    assert back.model_name == "lagrange-euler"
    assert back.info() == model.info()
    assert back.joint_names == model.joint_names
    q, v, a = (rng.uniform(-1, 1, (20, model.nq)) for _ in range(3))
    assert np.array_equal(back.rnea(q, v, a), model.rnea(q, v, a))
    assert np.array_equal(back.crba(q), model.crba(q))
    # The lock and the gravity travelled: without them M and G differ.
    plain = armcheck.load(URDF / "panda.urdf", tip="panda_hand")
    assert not np.array_equal(plain.gravity(q), back.gravity(q))
    assert back.info()["gravity"] == [0.0, 0.5, -9.8]


def test_a_string_model_keeps_its_source_name() -> None:
    text = (URDF / "planar_2link.urdf").read_text()
    model = armcheck.loads(text, source="mine.urdf")
    back = pickle.loads(pickle.dumps(model))
    assert back.info()["source"] == "mine.urdf"
    assert repr(back) == repr(model)


def _crba_in_child(model: armcheck.Model) -> bytes:
    result: bytes = model.crba(np.full(model.nq, 0.25)).tobytes()
    return result


def test_a_model_crosses_into_another_process() -> None:
    model = armcheck.load(URDF / "ur5.urdf")
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.apply(_crba_in_child, (model,))
    assert there == model.crba(np.full(6, 0.25)).tobytes()
