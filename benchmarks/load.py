"""Load for the benchmarks' rows under load: processes that keep a core busy."""

from __future__ import annotations

import multiprocessing
import time


def _spin(until: float) -> None:
    while time.perf_counter() < until:
        pass


def busy(seconds: float) -> multiprocessing.Process:
    """A started process that keeps one core busy for `seconds` (terminate it when done)."""
    process = multiprocessing.Process(target=_spin, args=(time.perf_counter() + seconds,))
    process.start()
    return process
