"""Batches (N × nq, one row per state) against loops of single calls:
bit-identical, since both go through the same per-state function."""

from __future__ import annotations

from typing import Callable, Dict, List

import numpy as np
import pytest
from numpy.typing import NDArray

import armcheck

Vec = NDArray[np.float64]
Kernel = Callable[[armcheck.Model, List[Vec]], Vec]

KERNELS: Dict[str, Kernel] = {
    "rnea": lambda m, x: armcheck.rnea(m, x[0], x[1], x[2]),
    "crba": lambda m, x: armcheck.crba(m, x[0]),
    "aba": lambda m, x: armcheck.aba(m, x[0], x[1], x[2]),
    "gravity": lambda m, x: armcheck.gravity(m, x[0]),
    "nonlinear_effects": lambda m, x: armcheck.nonlinear_effects(m, x[0], x[1]),
    "coriolis_matrix": lambda m, x: armcheck.coriolis_matrix(m, x[0], x[1]),
    "fk": lambda m, x: armcheck.fk(m, x[0]),
    "jacobian": lambda m, x: armcheck.jacobian(m, x[0]),
}


def batch(model: armcheck.Model, rng: np.random.Generator, n: int) -> List[Vec]:
    return [rng.uniform(-2, 2, (n, model.nq)) for _ in range(3)]


@pytest.mark.parametrize("name", KERNELS)
def test_batch_equals_loop_bit_for_bit(
    ur5: armcheck.Model, name: str, rng: np.random.Generator
) -> None:
    kernel = KERNELS[name]
    x = batch(ur5, rng, 1000)
    together = kernel(ur5, x)
    one_by_one = np.stack([kernel(ur5, [xi[k] for xi in x]) for k in range(1000)])
    assert together.shape == one_by_one.shape
    assert together.shape[0] == 1000
    assert np.array_equal(together, one_by_one)
    first = kernel(ur5, [xi[:1] for xi in x])
    assert np.array_equal(first[0], one_by_one[0])


@pytest.mark.parametrize("threads", [1, 2, 3, None])
def test_any_number_of_threads_gives_the_same_bits(
    ur5: armcheck.Model, threads: int, rng: np.random.Generator
) -> None:
    x = batch(ur5, rng, 257)
    expected = armcheck.rnea(ur5, *x)
    try:
        armcheck.set_num_threads(threads)
        assert armcheck.get_num_threads() >= 1
        if threads is not None:
            assert armcheck.get_num_threads() == threads
        assert np.array_equal(armcheck.rnea(ur5, *x), expected)
    finally:
        armcheck.set_num_threads(None)


def test_layouts_and_array_likes_give_the_same_bits(
    ur5: armcheck.Model, rng: np.random.Generator
) -> None:
    q, v, a = batch(ur5, rng, 50)
    expected = armcheck.rnea(ur5, q, v, a)
    fortran = [np.asfortranarray(x) for x in (q, v, a)]
    assert not fortran[0].flags.c_contiguous
    assert np.array_equal(armcheck.rnea(ur5, *fortran), expected)
    # Every other row of a larger array: strided, not copied.
    wide = [np.repeat(x, 2, axis=0)[::2] for x in (q, v, a)]
    assert np.array_equal(armcheck.rnea(ur5, *wide), expected)
    reversed_rows = [x[::-1] for x in (q, v, a)]
    assert np.array_equal(armcheck.rnea(ur5, *reversed_rows), expected[::-1])
    assert np.array_equal(armcheck.rnea(ur5, q.tolist(), v.tolist(), a.tolist()), expected)
    ints = armcheck.gravity(ur5, [0, 1, 0, 0, 0, 0])
    assert np.array_equal(ints, armcheck.gravity(ur5, np.array([0.0, 1.0, 0, 0, 0, 0])))
    assert ints.dtype == np.float64


def test_an_empty_batch_gives_an_empty_result(ur5: armcheck.Model) -> None:
    empty = np.zeros((0, ur5.nq))
    assert armcheck.crba(ur5, empty).shape == (0, 6, 6)
    assert armcheck.rnea(ur5, empty, empty, empty).shape == (0, 6)


def test_shapes(ur5: armcheck.Model) -> None:
    q = np.zeros(6)
    assert armcheck.rnea(ur5, q, q, q).shape == (6,)
    assert armcheck.crba(ur5, q).shape == (6, 6)
    assert armcheck.fk(ur5, q).shape == (4, 4)
    assert armcheck.jacobian(ur5, q).shape == (6, 6)
    m = armcheck.crba(ur5, np.full(6, 0.3))
    assert np.array_equal(m, m.T)  # both triangles, exactly symmetric
