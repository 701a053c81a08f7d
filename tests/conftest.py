"""Shared fixtures of the test suite."""

import subprocess
import time

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")


@pytest.fixture
def rng():
    """A seeded random generator, so that every test is reproducible."""
    return np.random.default_rng(20091822)


def _start_and_wait(command, storage, stderr=subprocess.DEVNULL, grow=20_000):
    """Start a run and return its process once its storage file has grown by `grow` bytes.

    os.stat does not open the file that the run writes (4.6 kB a frame here).
    """
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=stderr, text=True)
    deadline, start_size = time.monotonic() + 120, None
    while time.monotonic() < deadline and process.poll() is None:
        if not storage.is_file():
            start_size = None
        elif start_size is None:
            start_size = storage.stat().st_size
        elif storage.stat().st_size > start_size + grow:
            break
        time.sleep(0.02)
    return process


@pytest.fixture
def start_and_wait():
    """Start a command-line run; returns once its storage file has grown (see _start_and_wait)."""
    return _start_and_wait
