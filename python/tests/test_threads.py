"""A batch releases the GIL: other Python threads run while it computes."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import armcheck

from conftest import URDF


def batch(n: int) -> np.ndarray:
    return np.random.default_rng(7).uniform(-1, 1, (n, 48))


def test_python_runs_while_a_batch_computes() -> None:
    """While one thread computes a long batch on the calling thread alone,
    the main thread keeps counting; with the GIL held it could not count
    at all until the batch ended."""
    model = armcheck.load(URDF / "chain48.urdf")
    q = batch(20_000)
    armcheck.set_num_threads(1)
    try:
        started = time.perf_counter()
        model.crba(q[:2000])
        one_tenth = time.perf_counter() - started
        done = threading.Event()
        counted = 0

        def work() -> None:
            model.crba(q)
            done.set()

        worker = threading.Thread(target=work)
        worker.start()
        time.sleep(one_tenth / 4)  # the worker is inside the batch now
        while not done.is_set():
            counted += 1
        worker.join()
    finally:
        armcheck.set_num_threads(None)
    assert counted > 1000, f"the main thread counted {counted} while the batch ran"
