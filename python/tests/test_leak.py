"""No leak: a million calls leave the resident set (RSS) within 10 MB."""

from __future__ import annotations

import numpy as np

import armcheck

from conftest import URDF


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    import resource

    return pages * resource.getpagesize()


def test_a_million_calls_do_not_grow_the_rss() -> None:
    model = armcheck.load(URDF / "ur5.urdf")
    q = np.full(6, 0.3)
    qs = np.full((4, 6), 0.3)
    for _ in range(10_000):  # warm up: caches, the allocator's arenas
        model.rnea(q, q, q)
    before = rss_bytes()
    for _ in range(250_000):
        model.rnea(q, q, q)
        model.crba(q)
        model.gravity(qs)
        armcheck.fk(model, q)
    grown = rss_bytes() - before
    assert grown < 10 << 20, f"RSS grew by {grown / 2**20:.1f} MB over 10^6 calls"
