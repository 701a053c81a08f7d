"""Shared fixtures of the test suite."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")


@pytest.fixture
def rng():
    """A seeded random generator, so that every test is reproducible."""
    return np.random.default_rng(20091822)
