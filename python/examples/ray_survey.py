"""The survey of ``armcheck survey`` as Ray tasks, one task per description.

    python ray_survey.py CORPUS… [--package-path DIR] [--budget S] -o rows.jsonl
    armcheck survey merge rows.jsonl -o survey.md

The corpus, its order and every row are the CLI's (``armcheck.survey_corpus``,
``armcheck.survey_one``): the rows equal ``armcheck survey``'s, row for row,
but for ``seconds`` (``--compare CLI_ROWS.jsonl`` checks it: every value
exactly, but floats to a relative 1e-14, see :data:`LAST_BITS`). The budget is
kept here: a task still running at its budget is cancelled (its worker
process killed) and gets the CLI's timed-out row. The memory cap is not set
(Ray's workers map more address space than a cap would allow; Ray's own
memory monitor kills tasks when the node runs short). Compare with a CLI
built with the package's engines: with MuJoCo (``"mujoco" in
armcheck.model_names()``) the rows have MuJoCo's importer check and its model
in the crosscheck, so build the CLI with ``--features mujoco`` then, without
it otherwise (.ci/run builds both with it). The local cluster has
``--num-cpus`` workers (2 in CI); on a real cluster give ``--address``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any, Dict, List, Tuple

import ray  # type: ignore[import-not-found, import-untyped, unused-ignore]

import armcheck


@ray.remote(max_retries=0)  # type: ignore[misc, untyped-decorator, unused-ignore]
def survey_task(description: Dict[str, Any], options: Dict[str, Any]) -> Dict[str, Any]:
    """One description's row (a Ray task)."""
    return armcheck.survey_one(description, options)


def survey(
    corpus: List[Dict[str, Any]], options: Dict[str, Any], workers: int
) -> List[Dict[str, Any]]:
    """Every description's row, at most ``workers`` tasks running at once, so
    that a task starts when it is submitted and its budget counts from then."""
    budget = float(options["budget"])
    queue = list(corpus)
    running: Dict[Any, Tuple[Dict[str, Any], float]] = {}
    rows: List[Dict[str, Any]] = []
    while queue or running:
        while queue and len(running) < workers:
            d = queue.pop(0)
            running[survey_task.remote(d, options)] = (d, time.monotonic())
        nearest = min(start + budget for _, start in running.values())
        done, _ = ray.wait(
            list(running), num_returns=1, timeout=max(0.0, nearest - time.monotonic())
        )
        for ref in done:
            d, start = running.pop(ref)
            row: Dict[str, Any] = ray.get(ref)
            rows.append(row)
            print(f"[{len(rows)}] {row['file']} {row['status']}", file=sys.stderr)
        now = time.monotonic()
        for ref, (d, start) in list(running.items()):
            if now - start >= budget:
                ray.cancel(ref, force=True)
                del running[ref]
                rows.append(armcheck.survey_timed_out(d, options, now - start))
                print(f"[{len(rows)}] {d['file']} timed-out", file=sys.stderr)
    rows.sort(key=lambda r: int(r["index"]))
    return rows


def without_timings(row: Dict[str, Any]) -> Dict[str, Any]:
    """A row less its wall time."""
    return {k: v for k, v in row.items() if k != "seconds"}


# Two numbers are the same when they differ by at most this relative amount:
# the CLI binary and the Python extension are two compilations of the library,
# and their crosscheck errors (numbers near 1e-16) were seen to differ in the
# last bit, 1 or 2 units in the last place; every other value is compared exactly.
LAST_BITS = 1e-14


def same(a: Any, b: Any) -> bool:
    """Whether two JSON values are equal, floats to :data:`LAST_BITS`."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or abs(a - b) <= LAST_BITS * max(abs(a), abs(b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def compare(rows: List[Dict[str, Any]], cli_rows_path: str) -> List[str]:
    """Where ``rows`` differ from the CLI's rows file (empty: equal)."""
    with open(cli_rows_path, encoding="utf-8") as f:
        cli = sorted(
            (json.loads(line) for line in f if line.strip()), key=lambda r: int(r["index"])
        )
    if len(cli) != len(rows):
        return [f"{len(rows)} rows here, {len(cli)} from the CLI"]
    return [
        f"row {a['index']} ({a['file']}) differs"
        for a, b in zip(rows, cli)
        if not same(without_timings(a), without_timings(b))
    ]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("paths", nargs="+", help="files or folders of .urdf files")
    parser.add_argument("-o", "--out", required=True, help="the rows, one JSON line each")
    parser.add_argument("--package-path", action="append", default=[], help="package:// roots")
    parser.add_argument("--budget", type=float, default=None, help="seconds per description")
    parser.add_argument("--num-cpus", type=int, default=2, help="workers of the local cluster")
    parser.add_argument("--address", default=None, help="an existing Ray cluster")
    parser.add_argument("--compare", default=None, help="the CLI's rows: exit 1 if they differ")
    args = parser.parse_args()

    corpus = armcheck.survey_corpus(args.paths)
    options = armcheck.survey_options(package_path=args.package_path, budget=args.budget)
    # One thread a task, as the CLI's children run: the last bits of a
    # crosscheck's errors depend on how its states are split among threads.
    one_thread = {"env_vars": {"RAYON_NUM_THREADS": "1"}}
    if args.address:
        ray.init(address=args.address, runtime_env=one_thread)
    else:
        ray.init(num_cpus=args.num_cpus, include_dashboard=False, runtime_env=one_thread)
    workers = int(ray.cluster_resources().get("CPU", args.num_cpus))
    rows = survey(corpus, options, workers)
    with open(args.out, "w", encoding="utf-8") as f:
        for row in rows:
            f.write(json.dumps(row) + "\n")
    if args.compare:
        differences = compare(rows, args.compare)
        for d in differences:
            print(f"ray_survey: {d}", file=sys.stderr)
        if differences:
            return 1
        print(f"ray_survey: {len(rows)} rows equal the CLI's (but for seconds)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
