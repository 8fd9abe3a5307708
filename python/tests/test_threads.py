"""A batch releases the GIL: other Python threads run while it computes."""

from __future__ import annotations

import hashlib
import os
import threading
import time
from typing import Callable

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


def two_threads_over_serial(work: Callable[[], object]) -> float:
    """The wall time of `work` on two threads at once over twice in a row:
    0.5 with two free cores and the GIL released, 1 with the GIL held."""
    started = time.perf_counter()
    work()
    work()
    serial = time.perf_counter() - started
    threads = [threading.Thread(target=work) for _ in range(2)]
    started = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return (time.perf_counter() - started) / serial


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="needs 2 cores")
def test_two_threads_take_less_than_the_serial_time() -> None:
    """Two threads each computing a batch on their own thread take < 0.7 ×
    the time of both batches one after the other, whenever the machine
    gives two cores: hashlib (which releases the GIL) measures that first,
    in the same tries. The best of five tries, since the machine is shared."""
    model = armcheck.load(URDF / "chain48.urdf")
    q = batch(4000)
    data = bytes(16 << 20)
    tries = []
    armcheck.set_num_threads(1)
    try:
        for _ in range(5):
            reference = two_threads_over_serial(lambda: hashlib.sha256(data).digest())
            ours = two_threads_over_serial(lambda: model.crba(q))
            tries.append((reference, ours))
            if reference < 0.6 and ours < 0.7:
                break
    finally:
        armcheck.set_num_threads(None)
    if min(r for r, _ in tries) >= 0.6:
        pytest.skip(f"the machine gives no second core now (hashlib's ratios {tries})")
    assert min(o for r, o in tries if r < 0.6) < 0.7, f"(hashlib, armcheck) ratios: {tries}"
