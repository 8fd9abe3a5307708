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
    armcheck.set_num_threads(1)
    try:
        for f in ops.values():  # warm up: every thread's model cache
            two_threads_over_serial(f)
        ratios: Dict[str, List[float]] = {k: [] for k in ops}
        for _ in range(args.tries):
            for name, f in ops.items():
                ratios[name].append(two_threads_over_serial(f))
    finally:
        armcheck.set_num_threads(None)
    print(f"two threads / serial, {args.states} states, {args.tries} tries (min / median)")
    for name, r in ratios.items():
        print(f"  {name:<26} {min(r):5.2f} / {statistics.median(r):5.2f}")


if __name__ == "__main__":
    main()
