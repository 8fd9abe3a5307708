"""armcheck's batches, per state, against Pinocchio's C++ per call (the
``../shared/bench-anchors`` harness), and armcheck's Python calls against
Pinocchio's, in one sitting (a benchmark, not a test; figures in
docs/guide/python.md).

    python python/bench/anchors.py [ROBOT ...] [--calls N] [--reps R] [--anchors DIR]

ROBOT: names of the harness's models (``DIR/build/models/models.tsv``;
default ``ur5``), timed from the same URDF files it times. Needs the
harness built (``DIR/build/bench_pinocchio_native``, ``DIR/build/models``);
it is not rebuilt or run as a whole here.

Method (the harness's): N calls, each on its own pre-generated random state;
R repeats, round-robin over everything timed for a robot: per repeat,
armcheck's batch of N states on one thread (``set_num_threads(1)``) and on
every core, N single armcheck and ``pin`` Python calls, then one run of the
harness's Pinocchio C++ binaries (native ``-march=native`` and the wheel's
library; each its own warm-up and one block of N calls). Nothing is
pinned: the harness pins its binaries to CPU 1, but on the shared machine
other jobs are pinned there too, and the Python side runs unpinned, so
pinning only the C++ side would compare unlike conditions. Medians and minima over the repeats, ns per state
or call. Pinocchio's ``crba`` fills the upper triangle; armcheck's the full
matrix.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import time
from pathlib import Path
from typing import Callable, Dict, List

import numpy as np
import pinocchio as pin  # type: ignore[import-untyped]

import armcheck

ROOT = Path(__file__).resolve().parents[2]
OPS = ("rnea", "crba")


def cpp(binary: Path, robot: str, model: Path, calls: int) -> Dict[str, float]:
    """One run of a harness binary: ns per call of each op (one block of `calls`)."""
    command = [str(binary), "bench", robot, str(model), str(calls), "1"]
    out = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    return {f[3]: float(f[4]) for f in (line.split("\t") for line in out.splitlines()) if len(f) > 4}


def bench(robot: str, anchors: Path, calls: int, reps: int) -> None:
    models = {
        f[0]: f for f in (line.split("\t") for line in (anchors / "build/models/models.tsv").read_text().splitlines())
    }
    urdf = anchors / models[robot][2]
    archive = anchors / models[robot][4]
    m = armcheck.load(urdf)
    pm = pin.buildModelFromUrdf(str(urdf))
    pd = pm.createData()
    assert pm.nq == m.nq, f"{robot}: pin has nq {pm.nq}, armcheck {m.nq}"
    rng = np.random.default_rng(1)
    q = rng.uniform(-np.pi, np.pi, (calls, m.nq))
    v, a = rng.uniform(-1, 1, (2, calls, m.nq))
    rows = [(q[k], v[k], a[k]) for k in range(calls)]

    def batch(threads: int | None, f: Callable[[], object]) -> Callable[[], None]:
        def run() -> None:
            armcheck.set_num_threads(threads)
            try:
                f()
            finally:
                armcheck.set_num_threads(None)

        return run

    def single(f: Callable[[np.ndarray, np.ndarray, np.ndarray], object]) -> Callable[[], None]:
        def run() -> None:
            for qk, vk, ak in rows:
                f(qk, vk, ak)

        return run

    timed: Dict[str, Callable[[], None]] = {
        "rnea armcheck batch 1 thread": batch(1, lambda: m.rnea(q, v, a)),
        "crba armcheck batch 1 thread": batch(1, lambda: m.crba(q)),
        "rnea armcheck batch all cores": batch(None, lambda: m.rnea(q, v, a)),
        "crba armcheck batch all cores": batch(None, lambda: m.crba(q)),
        "rnea armcheck Python call": single(lambda qk, vk, ak: m.rnea(qk, vk, ak)),
        "crba armcheck Python call": single(lambda qk, vk, ak: m.crba(qk)),
        "rnea pin Python call": single(lambda qk, vk, ak: pin.rnea(pm, pd, qk, vk, ak)),
        "crba pin Python call": single(lambda qk, vk, ak: pin.crba(pm, pd, qk)),
    }
    binaries = {
        "native": (anchors / "build/bench_pinocchio_native", archive),
        "wheel": (anchors / "build/bench_pinocchio_wheel", urdf),
    }
    for f in timed.values():  # warm up
        f()
    times: Dict[str, List[float]] = {}
    for _ in range(reps):
        for name, f in timed.items():
            started = time.perf_counter()
            f()
            times.setdefault(name, []).append((time.perf_counter() - started) / calls * 1e9)
        for variant, (binary, model) in binaries.items():
            for op, ns in cpp(binary, robot, model, calls).items():
                if op in OPS:
                    times.setdefault(f"{op} pin C++ {variant}", []).append(ns)
    median = {k: statistics.median(t) for k, t in times.items()}
    low = {k: min(t) for k, t in times.items()}
    print(f"{robot} ({m.nq} joints), {calls} states x {reps} repeats, ns per state or call (median / min)")
    for name in sorted(times):
        print(f"  {name:<32} {median[name]:9.1f} / {low[name]:9.1f}")
    for op in OPS:
        for mine, theirs in (
            ("armcheck batch 1 thread", "pin C++ native"),
            ("armcheck batch 1 thread", "pin C++ wheel"),
            ("armcheck Python call", "pin Python call"),
        ):
            a_, b_ = f"{op} {mine}", f"{op} {theirs}"
            print(f"  {op}: {mine} / {theirs} = {median[a_] / median[b_]:.2f} (minima {low[a_] / low[b_]:.2f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("robots", nargs="*", default=["ur5"])
    parser.add_argument("--calls", type=int, default=10_000)
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--anchors", type=Path, default=ROOT.parent / "shared" / "bench-anchors")
    args = parser.parse_args()
    for robot in args.robots:
        bench(robot, args.anchors, args.calls, args.reps)


if __name__ == "__main__":
    main()
