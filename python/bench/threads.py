"""Two Python threads each computing a batch, against the same two batches
one after the other (a benchmark, not a test; figures in
docs/guide/python.md).

    python python/bench/threads.py [--tries T] [--states N]

With the GIL released and two free cores the ratio is 0.5; with the GIL
held, 1. ``set_num_threads(1)``: each batch runs on its calling thread, so
the two threads are the only parallelism. ``hashlib.sha256`` of 16 MB (it
releases the GIL and touches little memory) says what the machine gives in
the same tries. The ops separate the suspects: ``crba`` on chain48 writes
18 KB per state (N = 4,000: a fresh 74 MB array, beyond glibc's mmap
threshold, so every page of it faults on first write and is unmapped when
freed), ``rnea`` on chain48 writes 384 B per state, and ``crba`` in pieces
of N/10 states writes the same values into arrays small enough for malloc
to reuse. Two NumPy references write as much as ``crba`` (both release
the GIL in their loops): ``np.add`` into a fresh array of that size, and
into one array allocated once per thread. Tries are interleaved (a slow spell of the shared machine hits
one try of every op); the minimum and the median over the tries are printed.

Two more rows put the batch's own parallelism beside it (``crba`` on
chain48, the default ``set_num_threads(None)``: rayon's pool, one worker per
core): one batch on the pool over the same batch on the calling thread
(what the pool gives one caller: 0.5 on two free cores; row "pool /
caller"), and two Python threads each running a pooled batch over the two
pooled batches in a row (row "2 threads on pool").
The two threads then share the pool's two workers, so that last ratio is 1
at best: on two cores, two threads × a pooled batch cannot beat the pooled
batches one after the other, and it is the first ratio, not the threads,
that says whether a batch uses both cores.
"""

from __future__ import annotations

import argparse
import hashlib
import statistics
import threading
import time
from pathlib import Path
from typing import Callable, Dict, List

import numpy as np

import armcheck

ROOT = Path(__file__).resolve().parents[2]


def two_threads_over_serial(work: Callable[[], object]) -> float:
    """The wall time of `work` on two threads at once over twice in a row."""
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


def pool_over_caller(work: Callable[[], object]) -> float:
    """The wall time of `work` on rayon's pool over on the calling thread."""
    armcheck.set_num_threads(1)
    started = time.perf_counter()
    work()
    alone = time.perf_counter() - started
    armcheck.set_num_threads(None)
    started = time.perf_counter()
    work()
    return (time.perf_counter() - started) / alone


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tries", type=int, default=7)
    parser.add_argument("--states", type=int, default=4000)
    args = parser.parse_args()
    chain = armcheck.load(ROOT / "urdf" / "chain48.urdf")
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, (args.states, chain.nq))
    v = rng.uniform(-1, 1, q.shape)
    pieces = np.array_split(q, 10)
    data = bytes(16 << 20)
    ones = np.ones((args.states, chain.nq, chain.nq))
    reused = threading.local()

    def add_into_reused() -> object:
        if not hasattr(reused, "out"):
            reused.out = np.empty_like(ones)
        return np.add(ones, 1.0, out=reused.out)

    ops: Dict[str, Callable[[], object]] = {
        "hashlib sha256 16 MB": lambda: hashlib.sha256(data).digest(),
        "crba chain48": lambda: chain.crba(q),
        "crba chain48, 10 pieces": lambda: [chain.crba(p) for p in pieces],
        "rnea chain48": lambda: chain.rnea(q, v, v),
        "numpy add, fresh out": lambda: np.add(ones, 1.0),
        "numpy add, reused out": add_into_reused,
    }

    def on_caller(f: Callable[[], object]) -> Callable[[], float]:
        def ratio() -> float:
            armcheck.set_num_threads(1)
            return two_threads_over_serial(f)

        return ratio

    def on_pool() -> float:
        armcheck.set_num_threads(None)
        return two_threads_over_serial(lambda: chain.crba(q))

    rows: Dict[str, Callable[[], float]] = {name: on_caller(f) for name, f in ops.items()}
    rows["crba chain48, pool / caller"] = lambda: pool_over_caller(lambda: chain.crba(q))
    rows["crba chain48, 2 threads on pool"] = on_pool
    try:
        for row in rows.values():  # warm up: every thread's model cache
            row()
        ratios: Dict[str, List[float]] = {k: [] for k in rows}
        for _ in range(args.tries):
            for name, row in rows.items():
                ratios[name].append(row())
    finally:
        armcheck.set_num_threads(None)
    print(f"wall-time ratios (two threads / serial unless named), {args.states} states, {args.tries} tries (min / median)")
    for name, r in ratios.items():
        print(f"  {name:<32} {min(r):5.2f} / {statistics.median(r):5.2f}")


if __name__ == "__main__":
    main()
