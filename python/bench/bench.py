"""armcheck from Python against Pinocchio's Python calls, and batches against
armcheck's own Rust kernels (a benchmark, not a test; figures in
docs/guide/python.md).

    python python/bench/bench.py [URDF] [--calls N] [--reps R] [--testspeed]

Method (that of ``../shared/bench-anchors``): every timed block makes N calls,
each on its own pre-generated random state (q uniform in [-pi, pi], v, a
uniform in [-1, 1]); R repeats taken round-robin over all ops, so that a slow
spell on the shared machine hits one repeat of several ops rather than every
repeat of one op; the median (and the minimum) over the repeats, in ns per
call. Compare only ratios taken in one run.

* single: ``armcheck.rnea(m, q, v, a)`` / ``armcheck.crba(m, q)`` against
  ``pin.rnea(model, data, q, v, a)`` / ``pin.crba(model, data, q)``, one
  Python call each.
* batch: one call on an N x nq array, per state, on one thread
  (``set_num_threads(1)``) and on every core; with ``--testspeed``, against
  ``cargo run --release --example testspeed`` (armcheck's Rust kernels, one
  thread, the same methodology), so the binding's cost per state shows.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import time
from pathlib import Path
from typing import Callable, Dict, List

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]

import armcheck

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("urdf", nargs="?", default=str(ROOT / "urdf" / "ur5.urdf"))
    parser.add_argument("--calls", type=int, default=10_000)
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--testspeed", action="store_true")
    args = parser.parse_args()
    n_calls = args.calls

    m = armcheck.load(args.urdf)
    pm = pin.buildModelFromUrdf(args.urdf)
    pd = pm.createData()
    assert pm.nq == m.nq, "the benchmark needs a chain without continuous joints or branches"
    rng = np.random.default_rng(1)
    q = rng.uniform(-np.pi, np.pi, (n_calls, m.nq))
    v, a = rng.uniform(-1, 1, (2, n_calls, m.nq))
    rows = [(q[k], v[k], a[k]) for k in range(n_calls)]

    def single(f: Callable[[np.ndarray, np.ndarray, np.ndarray], object]) -> Callable[[], None]:
        def run() -> None:
            for qk, vk, ak in rows:
                f(qk, vk, ak)

        return run

    def batch(threads: int | None, f: Callable[[], object]) -> Callable[[], None]:
        def run() -> None:
            armcheck.set_num_threads(threads)
            f()
            armcheck.set_num_threads(None)

        return run

    ops: Dict[str, Callable[[], None]] = {
        "rnea armcheck": single(lambda qk, vk, ak: m.rnea(qk, vk, ak)),
        "rnea pin": single(lambda qk, vk, ak: pin.rnea(pm, pd, qk, vk, ak)),
        "crba armcheck": single(lambda qk, vk, ak: m.crba(qk)),
        "crba pin": single(lambda qk, vk, ak: pin.crba(pm, pd, qk)),
        "rnea batch 1 thread": batch(1, lambda: m.rnea(q, v, a)),
        "crba batch 1 thread": batch(1, lambda: m.crba(q)),
        "rnea batch all cores": batch(None, lambda: m.rnea(q, v, a)),
        "crba batch all cores": batch(None, lambda: m.crba(q)),
    }
    for f in ops.values():  # warm up
        f()
    times: Dict[str, List[float]] = {k: [] for k in ops}
    for _ in range(args.reps):
        for name, f in ops.items():
            started = time.perf_counter()
            f()
            times[name].append((time.perf_counter() - started) / n_calls * 1e9)
    median = {k: statistics.median(t) for k, t in times.items()}
    print(f"{m.name} ({m.nq} joints), {n_calls} states x {args.reps} repeats, ns per call (median / min)")
    for name, t in times.items():
        print(f"  {name:<24} {median[name]:9.0f} / {min(t):9.0f}")
    for op in ("rnea", "crba"):
        print(f"  {op}: armcheck / pin per Python call = {median[op + ' armcheck'] / median[op + ' pin']:.2f}")
    if args.testspeed:
        out = subprocess.run(
            ["cargo", "run", "-q", "--release", "--example", "testspeed", "--", args.urdf,
             "--json", "--calls", str(n_calls), "--reps", str(args.reps)],
            cwd=ROOT, check=True, capture_output=True, text=True,
        ).stdout
        rust = json.loads(out)["ops"]
        for op in ("rnea", "crba"):
            kernel = rust[op]["median_ns"]
            print(f"  {op}: Rust kernel {kernel:.0f} ns; batch on 1 thread / Rust kernel = "
                  f"{median[op + ' batch 1 thread'] / kernel:.2f}")


if __name__ == "__main__":
    main()
