"""Tests of the health check of time runs (pollenpde.numerics.health)."""

import numpy as np
import pde
import pytest

from pollenpde import UnstableRunError
from pollenpde.numerics.health import HealthTracker


@pytest.mark.parametrize(
    "value, problem", [(np.nan, "NaN"), (np.inf, "infinite"), (-1.0, "negative density")]
)
def test_health_tracker_names_time_step_and_cause(value, problem):
    grid = pde.UnitGrid([4])
    field = pde.ScalarField(grid, [1.0, 2.0, value, 1.0])
    above = HealthTracker(dt=0.04, stable_dt=0.02)
    with pytest.raises(UnstableRunError, match=problem) as error:
        above.handle(field, 3.5)
    message = str(error.value)
    assert "t = 3.5" in message and "step 88" in message
    assert "dt = 0.04 is above the stability limit 0.02" in message
    within = HealthTracker(dt=0.01, stable_dt=0.02)
    with pytest.raises(UnstableRunError, match=r"within the stability limit .* stiff reaction"):
        within.handle(field, 3.5)
    within.handle(pde.ScalarField(grid, 1.0), 3.6)  # a healthy state passes
